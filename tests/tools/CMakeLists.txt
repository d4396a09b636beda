fovea_add_test(NAME tst_oneeurofilter SOURCES tst_oneeurofilter.cpp LIBS fovea_tools LABELS unit)
