# One tst_<unit> executable per unit, registered with CTest and labelled
# unit, gl, gui, cli, pacs or package.
include(FoveaTest.cmake)
add_subdirectory(render)
add_subdirectory(tools)
add_subdirectory(dicom)
add_subdirectory(pacs)
add_subdirectory(studies)
add_subdirectory(app)
add_subdirectory(packaging)
add_subdirectory(bench)
add_subdirectory(fuzz)
