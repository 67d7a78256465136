# ctest package.consumer: installs semloc from BUILD into a scratch prefix, then
# configures, builds and runs tests/package against the installed package only.
# cmake -DBUILD=<build dir> -DSOURCE=<tests/package> -DWORK=<scratch dir> -P run.cmake
file(REMOVE_RECURSE ${WORK})
foreach(step
    "${CMAKE_COMMAND};--install;${BUILD};--prefix;${WORK}/prefix"
    "${CMAKE_COMMAND};-S;${SOURCE};-B;${WORK}/build;-DCMAKE_BUILD_TYPE=Release;-DCMAKE_PREFIX_PATH=${WORK}/prefix"
    "${CMAKE_COMMAND};--build;${WORK}/build"
    "${WORK}/build/consumer")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package.consumer: '${step}' failed (${rc})")
  endif()
endforeach()
