# Sanitizer and fuzzing builds (docs/hardening.md). Each lives in its own build folder
# (`make test-asan` -> build-asan, `make fuzz` -> build-fuzz), never in build/.
#
#   -DLANCER_SANITIZE=address,undefined   every target instrumented (gcc or clang)
#   -DLANCER_SANITIZE=thread              ThreadSanitizer
#   -DLANCER_FUZZ=ON                      clang only: the libraries get
#                                         -fsanitize=fuzzer-no-link,address,undefined and the
#                                         targets of tests/fuzz link libFuzzer's main
#
# The flags go on every target, plugins included: a plugin is dlopen'ed into the
# instrumented process, and an uninstrumented one would hide its bugs. The Python module
# and the benchmarks are left out of these builds: the venv's interpreter does not load the
# sanitizer runtimes first, and the benchmarks would only measure the instrumentation.
set(LANCER_SANITIZE "" CACHE STRING "sanitizers for every target, e.g. address,undefined or thread")
option(LANCER_FUZZ "build the libFuzzer targets of tests/fuzz (clang only)" OFF)

if(LANCER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LANCER_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  if(LANCER_SANITIZE AND NOT LANCER_SANITIZE STREQUAL "address,undefined")
    message(FATAL_ERROR "LANCER_FUZZ builds with address,undefined; leave LANCER_SANITIZE unset")
  endif()
  set(LANCER_SANITIZE "address,undefined")
  # Coverage for libFuzzer without its main(), which only the fuzz targets link.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(LANCER_INSTRUMENTED OFF)
if(LANCER_SANITIZE)
  set(LANCER_INSTRUMENTED ON)
  add_compile_options(-fsanitize=${LANCER_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${LANCER_SANITIZE})
  if(LANCER_SANITIZE MATCHES "undefined")
    # A UBSan finding is a bug: it fails the run instead of printing and going on.
    # float-cast-overflow (a float beyond an integer's range, converted) is not part of
    # gcc's "undefined" group but is undefined behaviour all the same.
    add_compile_options(-fno-sanitize-recover=undefined)
    # Third-party header code that UBSan may not instrument, each entry with its reason.
    # The path is relative to the build folder (where Ninja runs the compiler), so that the
    # command line is the same in every clone and ccache hits another clone's objects; its
    # content's hash joins the command line, so that an edited list compiles again.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      set(ignorelist ${CMAKE_SOURCE_DIR}/tests/sanitizers/ubsan_ignorelist.txt)
      file(RELATIVE_PATH ignorelist_relative ${CMAKE_BINARY_DIR} ${ignorelist})
      file(MD5 ${ignorelist} ignorelist_md5)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ignorelist})
      add_compile_options(-fsanitize-ignorelist=${ignorelist_relative})
      add_compile_definitions(LANCER_UBSAN_IGNORELIST_MD5=${ignorelist_md5})
    endif()
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options(-fsanitize=float-cast-overflow -fno-sanitize-recover=float-cast-overflow)
      add_link_options(-fsanitize=float-cast-overflow)
    endif()
  endif()
endif()
