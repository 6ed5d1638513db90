# libFuzzer targets, one per input surface (tests/fuzz/README.md; run them with
# scripts/fuzz.sh). Added from tests/CMakeLists.txt when APIARY_FUZZ is on; clang only:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DAPIARY_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_all
#
# The fuzz targets are built with -fsanitize=fuzzer,address,undefined. The project
# libraries they reach are instrumented too (address,undefined and fuzzer-no-link: coverage
# feedback and sanitizer checks inside the code under test); their link options carry the
# sanitizer runtimes to every executable of this build, so the rest of the tree still links
# (in a fuzz build only). System libraries (yaml-cpp, fastcdr, Fast DDS) are not
# instrumented. UBSan does not recover: undefined behaviour is a crash, so a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "APIARY_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (Debian: clang, libclang-rt-14-dev)")
endif()

set(APIARY_FUZZ_SANITIZERS "address,undefined" CACHE STRING
    "Sanitizers of the fuzz build, besides fuzzer (a -fsanitize= list)")
set(APIARY_FUZZ_COMPILE_FLAGS -fsanitize=${APIARY_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                              -fno-omit-frame-pointer -g)

# The project libraries the targets link, directly or not.
set(APIARY_FUZZ_INSTRUMENTED apiary_core apiary_yaml apiary_msgs apiary_dds apiary_app
                             apiary_flight apiary_worker_role apiary_planner_role
                             apiary_station_role)
foreach(lib IN LISTS APIARY_FUZZ_INSTRUMENTED)
  target_compile_options(${lib} PRIVATE ${APIARY_FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer-no-link)
  target_link_options(${lib} INTERFACE -fsanitize=${APIARY_FUZZ_SANITIZERS})
endforeach()

# name and libraries (comma-separated); each target is fuzz_<name>.cpp.
set(APIARY_FUZZERS
    scenario          apiary_yaml,apiary_dds
    preset            apiary_app
    plan_file         apiary_app
    uav_state         apiary_dds,apiary_yaml,apiary_flight
    control_plan      apiary_dds,apiary_yaml,apiary_flight
    eval_problem      apiary_worker_role
    eval_batch        apiary_worker_role,apiary_yaml
    eval_result       apiary_dds
    formation_request apiary_planner_role,apiary_yaml
    worker_announce   apiary_dds
    agent_report      apiary_station_role
    planner_status    apiary_station_role)

set(APIARY_FUZZ_TARGETS "")
set(APIARY_FUZZ_LIST "")
list(LENGTH APIARY_FUZZERS n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 2)
  math(EXPR j "${i} + 1")
  list(GET APIARY_FUZZERS ${i} name)
  list(GET APIARY_FUZZERS ${j} libs)
  string(REPLACE "," ";" libs "${libs}")
  set(t fuzz_${name})
  add_executable(${t} ${CMAKE_CURRENT_LIST_DIR}/${t}.cpp)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(${t} PRIVATE ${libs} apiary_warnings)
  target_compile_definitions(${t} PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${t} PRIVATE ${APIARY_FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,${APIARY_FUZZ_SANITIZERS})
  list(APPEND APIARY_FUZZ_TARGETS ${t})
  string(APPEND APIARY_FUZZ_LIST "${t}\n")
endforeach()

# Seeds: the DDS samples from the generator, the shipped YAML files, the committed corpus
# (tests/fuzz/corpus/<target>/), all gathered into <build>/fuzz-corpus/<target>/.
add_executable(fuzz_make_corpus ${CMAKE_CURRENT_LIST_DIR}/make_corpus.cpp)
target_include_directories(fuzz_make_corpus PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(fuzz_make_corpus PRIVATE apiary_worker_role apiary_yaml apiary_warnings)
target_compile_definitions(fuzz_make_corpus PRIVATE APIARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(fuzz_make_corpus PRIVATE ${APIARY_FUZZ_COMPILE_FLAGS})

set(APIARY_FUZZ_CORPUS_DIR ${CMAKE_BINARY_DIR}/fuzz-corpus)
file(GLOB_RECURSE APIARY_FUZZ_SEED_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_LIST_DIR}/corpus/*
     ${PROJECT_SOURCE_DIR}/config/scenarios/*.yaml ${PROJECT_SOURCE_DIR}/config/optimizers/*.yaml)
add_custom_command(
  OUTPUT ${APIARY_FUZZ_CORPUS_DIR}/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${APIARY_FUZZ_CORPUS_DIR}
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0 $<TARGET_FILE:fuzz_make_corpus>
          ${APIARY_FUZZ_CORPUS_DIR}
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${APIARY_FUZZ_CORPUS_DIR}
          -P ${CMAKE_CURRENT_LIST_DIR}/gather_seeds.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${APIARY_FUZZ_CORPUS_DIR}/.stamp
  DEPENDS fuzz_make_corpus ${APIARY_FUZZ_SEED_FILES} ${CMAKE_CURRENT_LIST_DIR}/gather_seeds.cmake
  COMMENT "fuzz: seed corpora into ${APIARY_FUZZ_CORPUS_DIR}"
  VERBATIM)
add_custom_target(fuzz_corpus DEPENDS ${APIARY_FUZZ_CORPUS_DIR}/.stamp)

add_custom_target(fuzz_all DEPENDS ${APIARY_FUZZ_TARGETS} fuzz_corpus)

# For scripts/fuzz.sh: the targets, one a line.
file(WRITE ${CMAKE_BINARY_DIR}/fuzz-targets.txt "${APIARY_FUZZ_LIST}")
