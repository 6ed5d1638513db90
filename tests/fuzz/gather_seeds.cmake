# cmake -DSRC=<source tree> -DOUT=<corpus dir> -P gather_seeds.cmake: copies the shipped YAML
# files and the committed corpus (tests/fuzz/corpus/<target>/) into OUT/<target>/.
file(GLOB scenarios ${SRC}/config/scenarios/*.yaml)
file(COPY ${scenarios} DESTINATION ${OUT}/fuzz_scenario)
file(GLOB presets ${SRC}/config/optimizers/*.yaml)
file(COPY ${presets} DESTINATION ${OUT}/fuzz_preset)
file(GLOB targets LIST_DIRECTORIES true ${SRC}/tests/fuzz/corpus/*)
foreach(dir IN LISTS targets)
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB seeds ${dir}/*)
    file(COPY ${seeds} DESTINATION ${OUT}/${name})
  endif()
endforeach()
