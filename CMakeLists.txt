cmake_minimum_required(VERSION 3.25)
# C is required: Debian's VTK is built with MPI and its config looks for MPI::MPI_C.
project(spherecal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SPHERECAL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SPHERECAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SPHERECAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Only spherecal_core (and, with these options, the fuzz targets or the solver's TSan test):
# no views/, app/, tests/ and no VTK, GLFW, ImGui, CLI11 or MPI.
option(SPHERECAL_CORE_ONLY "Build only spherecal_core, the fuzz targets and the solver test" OFF)
option(SPHERECAL_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang; implies ASan + UBSan)"
  OFF)
option(SPHERECAL_TSAN "Build with ThreadSanitizer" OFF)

add_compile_options(-Wall -Wextra)
if(SPHERECAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPHERECAL_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14")
  endif()
  # Coverage instrumentation for everything; the targets add -fsanitize=fuzzer (libFuzzer's main).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SPHERECAL_SANITIZE OR SPHERECAL_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own aligned malloc when __SANITIZE_ADDRESS__ is defined; Debian's
  # Ceres was built without it, so the two disagree on how Eigen's heap memory is freed (ASan
  # reports a bad free inside Ceres' covariance). glibc's and ASan's malloc are both 16-byte
  # aligned on x86_64, so tell Eigen so, as the Ceres build assumed.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(SPHERECAL_TSAN)
  if(SPHERECAL_SANITIZE OR SPHERECAL_FUZZ)
    message(FATAL_ERROR "SPHERECAL_TSAN cannot be combined with SPHERECAL_SANITIZE or SPHERECAL_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core)
find_package(nlohmann_json 3 REQUIRED)
if(NOT SPHERECAL_CORE_ONLY)
  find_package(CLI11 REQUIRED)
  find_package(MPI REQUIRED COMPONENTS C)
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor FiltersSources FiltersCore FiltersGeneral
    RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation RenderingContext2D
    RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle IOImage)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
endif()
find_package(Threads REQUIRED)

if(SPHERECAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SPHERECAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Directory with the paper's reference data, beside the checkout (../shared) or bundled.
set(SPHERECAL_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Adds a GoogleTest executable NAME from SOURCES linked to LIBS, registered with ctest.
function(spherecal_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT SPHERECAL_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SPHERECAL_SOURCE_DIR="${SPHERECAL_SOURCE_DIR}")
  if(T_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(core)
if(SPHERECAL_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(SPHERECAL_CORE_ONLY)
  # The GUI's background solver thread depends only on core: its test (app/CMakeLists.txt in
  # the full build) is declared here too, so that the tsan preset can build it alone.
  spherecal_test(spherecal_solver_test SOURCES app/gui/solver_test.cc app/gui/solver.cc
    LIBS spherecal_core Threads::Threads)
else()
  add_subdirectory(views)
  add_subdirectory(app)
  add_subdirectory(tests)
endif()

# Layering: app -> views -> core, never upwards. CMake tolerates cycles between static
# libraries, so check the declared links here and fail the configure step on a violation.
function(spherecal_forbid_link target)
  get_target_property(libs ${target} LINK_LIBRARIES)
  foreach(forbidden ${ARGN})
    if(libs AND "${forbidden}" IN_LIST libs)
      message(FATAL_ERROR "layering: ${target} must not link ${forbidden}")
    endif()
  endforeach()
endfunction()
spherecal_forbid_link(spherecal_core spherecal_views spherecal_app VTK::RenderingCore glfw
  PkgConfig::IMGUI OpenGL::EGL)
if(NOT SPHERECAL_CORE_ONLY)
  spherecal_forbid_link(spherecal_views spherecal_app spherecal_cli glfw PkgConfig::IMGUI)
  # The commands that do not render start without the rendering libraries (app/CMakeLists.txt).
  spherecal_forbid_link(spherecal_cli spherecal_views spherecal_app VTK::RenderingCore glfw
    PkgConfig::IMGUI OpenGL::OpenGL OpenGL::EGL)
endif()
