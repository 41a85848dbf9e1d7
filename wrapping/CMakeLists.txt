# The lightfielddrr Python module (pybind11 + NumPy), built when both are found. Debian's ITK 5.2 has no
# WrapITK (ITK_WRAPPING is off and there is no python3-itk), so ITK .wrap files could be neither built nor
# tested here; pybind11 binds the module's classes directly instead.

# Debian's interpreter, which has NumPy (the first python3 on PATH may be another one).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the lightfielddrr module")
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module NumPy)
if(Python_FOUND AND Python_NumPy_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT pybind11_FOUND)
  message(STATUS "lightfielddrr Python module: not built (needs pybind11, Python 3 headers and NumPy)")
  return()
endif()

# The module links the library only: every check and file rule it applies is the library's, as for lfdrr.
# One file a Python class, as ITK and RTK keep their bindings; lightfielddrrModule.cxx makes the module.
pybind11_add_module(
  lightfielddrr
  MODULE
  lightfielddrrModule.cxx
  lightfielddrrCT.cxx
  lightfielddrrGeometry.cxx
  lightfielddrrSlab.cxx
  lightfielddrrDRR.cxx
  lightfielddrrRegistration.cxx
  lightfielddrrPython.h)
target_link_libraries(lightfielddrr PRIVATE LightFieldDRR)

# Each test file is one ctest case; they compare with files written by the lfdrr tool.
if(BUILD_TESTING AND TARGET lfdrr)
  set(_python_tests test_geometry_ct test_drr test_slab test_register test_errors test_readme test_rtimage test_interrupt
                    test_hostile_dicom)
  list(APPEND _python_tests test_hostile_files)
  list(APPEND _python_tests test_registration_dicom)
  list(APPEND _python_tests test_structure_set)
  list(APPEND _python_tests test_track)
  foreach(_test ${_python_tests})
    add_test(NAME LightFieldDRRPython.${_test}
             COMMAND ${Python_EXECUTABLE} -m unittest -v ${_test}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
    set_tests_properties(
      LightFieldDRRPython.${_test}
      PROPERTIES LABELS PYTHON
                 ENVIRONMENT
                 "PYTHONPATH=$<TARGET_FILE_DIR:lightfielddrr>;LFDRR_EXECUTABLE=$<TARGET_FILE:lfdrr>;LFDRR_README=${PROJECT_SOURCE_DIR}/README.md;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
