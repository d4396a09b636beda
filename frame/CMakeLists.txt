# The frame, without widgets: the scene model, the frame planner, the
# controller that drives the CPU and GL passes for the window, the
# headless renderer of `fovea render`, and the budgets they plan with.
# It links Qt Core, Gui, OpenGL and Concurrent, never Widgets (checked
# below), so "the frame has no widgets" holds by the build.
find_package(Qt6 REQUIRED COMPONENTS Concurrent)

add_library(fovea_frame STATIC
  Scene.h Scene.cpp
  CpuSceneRenderer.h CpuSceneRenderer.cpp
  ExportRenderer.h ExportRenderer.cpp
  Keyframes.h Keyframes.cpp
  ContextBudget.h ContextBudget.cpp
  MemoryBudget.h MemoryBudget.cpp
  FramePlanner.h FramePlanner.cpp
  ContextPassDriver.h ContextPassDriver.cpp
  HeadlessRenderer.h HeadlessRenderer.cpp
  PoolHandOff.h PoolHandOff.cpp
  RenderController.h RenderController.cpp
)
target_include_directories(fovea_frame PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_frame PUBLIC fovea_render Qt6::Core Qt6::Gui Qt6::OpenGL Qt6::Concurrent
  PRIVATE fovea_warnings)

# Qt Widgets' headers are not on this target's include path (it does not
# link the module), so a widget include fails to compile; a link to it is
# refused here.
foreach(target fovea_frame fovea_render)
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(lib IN LISTS links)
    if(lib MATCHES "Widgets")
      message(FATAL_ERROR "${target} links ${lib}: the frame library must stay free of Qt Widgets")
    endif()
  endforeach()
endforeach()
