# ctest package.consumer: installs semloc from BUILD into a scratch prefix, then
# configures, builds and runs tests/package against the installed package only; builds
# the example plugin (examples/dead_reckoning) and two bad plugins the same way, and runs
# the semloc program with each.
# cmake -DBUILD=<build dir> -DSOURCE=<tests/package> -DEXAMPLE=<examples/dead_reckoning>
#       -DSEMLOC=<semloc program> -DSCENARIO=<classroom.yaml> -DWORK=<scratch dir> -P run.cmake
file(REMOVE_RECURSE ${WORK})
function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package.consumer: '${ARGN}' failed (${rc}):\n${out}")
  endif()
endfunction()
set(prefix -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${WORK}/prefix)
run_step(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
run_step(${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK}/build ${prefix})
run_step(${CMAKE_COMMAND} --build ${WORK}/build)
run_step(${WORK}/build/consumer)
foreach(project example plugins)
  set(src ${EXAMPLE})
  if(project STREQUAL plugins)
    set(src ${SOURCE}/plugins)
  endif()
  run_step(${CMAKE_COMMAND} -S ${src} -B ${WORK}/${project} ${prefix})
  run_step(${CMAKE_COMMAND} --build ${WORK}/${project})
endforeach()

# The example runs as semloc's own methods do and is scored by the same evaluator.
set(plugin_run ${SEMLOC} run ${SCENARIO} -q --set duration=20 --set sensors.odometry={} --set localization.method=plugin
    --set localization.init=prior --set "localization.prior=[1.2, 1.2, 0]")
run_step(${plugin_run} --set localization.plugin.library=${WORK}/example/libsemloc_dead_reckoning.so -o ${WORK}/run)
file(READ ${WORK}/run/metrics.json metrics)
string(JSON method GET "${metrics}" method)
string(JSON features GET "${metrics}" features)
string(JSON frames GET "${metrics}" frames)
string(JSON mean GET "${metrics}" whole_run position_error_m mean)
if(NOT method STREQUAL "plugin" OR NOT features STREQUAL "odometry" OR NOT frames EQUAL 301 OR NOT mean GREATER 0)
  message(FATAL_ERROR "package.consumer: the plugin's run: method ${method}, features ${features}, ${frames} frames, "
                      "mean error ${mean}")
endif()

# A plugin for another ABI or with other layouts: exit 2 and the reason, before it runs.
foreach(kind abi layout)
  execute_process(COMMAND ${plugin_run} --set localization.plugin.library=${WORK}/plugins/libbad_${kind}.so
                          -o ${WORK}/bad_${kind} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  set(expected "was built for plugin ABI 999")
  if(kind STREQUAL layout)
    set(expected "was built with other type layouts")
  endif()
  string(FIND "${out}" "${expected}" at)
  if(NOT rc EQUAL 2 OR at EQUAL -1 OR EXISTS ${WORK}/bad_${kind})
    message(FATAL_ERROR "package.consumer: the ${kind} plugin gave ${rc}:\n${out}")
  endif()
endforeach()

# semloc's semantic method through the plugin path gives the in-tree run's estimate.
set(classroom ${SEMLOC} run ${SCENARIO} -q --set duration=20)
run_step(${classroom} -o ${WORK}/in_tree)
run_step(${classroom} --set localization.method=plugin
         --set localization.plugin.library=${WORK}/plugins/libbuiltin_semantic.so -o ${WORK}/through_plugin)
file(READ ${WORK}/in_tree/estimate.tum in_tree)
file(READ ${WORK}/through_plugin/estimate.tum through_plugin)
if(NOT in_tree STREQUAL through_plugin)
  message(FATAL_ERROR "package.consumer: the semantic method through the plugin path estimated otherwise")
endif()
