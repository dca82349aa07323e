cmake_minimum_required(VERSION 3.20)
project(pta_walker_msgs)

# The ROS 2 interface package of pta_walker. It builds unchanged with colcon on a normal ROS 2
# install, and with plain cmake against the ROS 2 Python wheels (see tests/README.md and
# tests/run_all.sh, which does the latter).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/FootPressure.msg"
  "msg/WalkState.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

# Workaround for the ROS 2 Python wheels: their exported `<pkg>__rosidl_generator_py` targets
# carry the wheel builder's Python and NumPy include directories (/opt/python/...), which do not
# exist here, so CMake refuses to generate. Point those targets at this build's Python and NumPy
# instead. Guarded: a target is only touched when one of its include directories does not exist,
# so on a normal ROS 2 install (all paths valid) nothing changes. Can be switched off with
# -DPTA_WALKER_MSGS_FIX_WHEEL_PY_INCLUDES=OFF.
option(PTA_WALKER_MSGS_FIX_WHEEL_PY_INCLUDES
  "Repair the Python include dirs of imported *__rosidl_generator_py targets when they point to missing paths"
  ON)
if(PTA_WALKER_MSGS_FIX_WHEEL_PY_INCLUDES)
  get_directory_property(_pta_imported IMPORTED_TARGETS)
  set(_pta_broken "")
  foreach(_target IN LISTS _pta_imported)
    if(NOT _target MATCHES "__rosidl_generator_py$")
      continue()
    endif()
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    foreach(_dir IN LISTS _dirs)
      # Generator expressions cannot be checked here; only plain paths are.
      if(NOT _dir MATCHES "^\\$<" AND NOT EXISTS "${_dir}")
        list(APPEND _pta_broken ${_target})
        break()
      endif()
    endforeach()
  endforeach()
  if(_pta_broken)
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
    message(STATUS
      "pta_walker_msgs: replacing missing Python include dirs of ${_pta_broken} with "
      "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
    foreach(_target IN LISTS _pta_broken)
      get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
      set(_kept "")
      foreach(_dir IN LISTS _dirs)
        if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
          list(APPEND _kept "${_dir}")
        endif()
      endforeach()
      list(APPEND _kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
      list(REMOVE_DUPLICATES _kept)
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endforeach()
  endif()
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
