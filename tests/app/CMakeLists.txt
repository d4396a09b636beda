fovea_add_test(NAME tst_scene SOURCES tst_scene.cpp LIBS fovea_app LABELS unit)
fovea_add_test(NAME tst_cli SOURCES tst_cli.cpp LIBS Qt6::Gui LABELS unit)
add_dependencies(tst_cli fovea)
fovea_add_test(NAME tst_mainwindow SOURCES tst_mainwindow.cpp LIBS fovea_app LABELS gui DISPLAY)
