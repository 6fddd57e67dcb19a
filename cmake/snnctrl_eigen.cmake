# Finds Eigen 3.3+ and defines the target Eigen3::Eigen, looking in this order:
#   1. an explicit location: Eigen3_DIR, Eigen3_ROOT or CMAKE_PREFIX_PATH;
#   2. the system package (libeigen3-dev and the like, CMake's default prefixes);
#   3. the PyPI package cmeel-eigen in the Python environment that builds us. pip's
#      isolated build puts build requirements in an overlay that is only on the
#      interpreter's sys.path, so we ask the interpreter (sys.path, not sysconfig).
# Nothing here changes what later find_package calls see: no CMAKE_PREFIX_PATH edits,
# no find_package(Python...) (which would make pybind11 skip its own FindPython).

find_package(Eigen3 3.3 QUIET NO_MODULE)
if(TARGET Eigen3::Eigen)
  message(STATUS "snnctrl: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
  return()
endif()

# The interpreter: scikit-build-core passes Python_EXECUTABLE; a plain cmake run
# takes python3 from PATH (or -DSNNCTRL_EIGEN_PYTHON=...).
if(DEFINED Python_EXECUTABLE)
  set(_snnctrl_eigen_python "${Python_EXECUTABLE}")
elseif(DEFINED Python3_EXECUTABLE)
  set(_snnctrl_eigen_python "${Python3_EXECUTABLE}")
else()
  find_program(SNNCTRL_EIGEN_PYTHON NAMES python3 python DOC "Python whose environment may hold cmeel-eigen")
  set(_snnctrl_eigen_python "${SNNCTRL_EIGEN_PYTHON}")
endif()

set(_snnctrl_cmeel_prefixes "")
if(_snnctrl_eigen_python)
  execute_process(
    COMMAND "${_snnctrl_eigen_python}" -c
      "import os,sys;print(';'.join(p for p in (os.path.join(d,'cmeel.prefix') for d in sys.path if d) if os.path.isdir(p)))"
    OUTPUT_VARIABLE _snnctrl_cmeel_prefixes OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _snnctrl_eigen_rc ERROR_QUIET)
  if(NOT _snnctrl_eigen_rc EQUAL 0)
    set(_snnctrl_cmeel_prefixes "")
  endif()
endif()
if(_snnctrl_cmeel_prefixes)
  find_package(Eigen3 3.3 QUIET NO_MODULE PATHS ${_snnctrl_cmeel_prefixes} NO_DEFAULT_PATH)
endif()
if(TARGET Eigen3::Eigen)
  message(STATUS "snnctrl: Eigen ${Eigen3_VERSION} from the PyPI package cmeel-eigen (${Eigen3_DIR})")
  return()
endif()

message(FATAL_ERROR
  "snnctrl needs Eigen 3.3 or newer and found none. It looked, in this order, for:\n"
  "  1. an explicit location: -DEigen3_DIR=<dir with Eigen3Config.cmake>, -DEigen3_ROOT or CMAKE_PREFIX_PATH;\n"
  "  2. the system package (Debian/Ubuntu: apt-get install libeigen3-dev);\n"
  "  3. the PyPI package cmeel-eigen in the environment of '${_snnctrl_eigen_python}'"
  " (pip install cmeel-eigen; found prefixes: '${_snnctrl_cmeel_prefixes}').\n"
  "Provide one of them.")
