# Compiles SOURCE (cmake -P) and passes only if compilation fails with EXPECT in the first
# error the compiler prints, so a contract violation is reported where it happens.
#   -DCXX=... -DSOURCE=... -DEXPECT=... -DFLAGS="a;b;c"
execute_process(COMMAND ${CXX} -std=c++20 -fsyntax-only ${FLAGS} ${SOURCE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${SOURCE} compiled, but it must be rejected")
endif()
string(REGEX MATCH "error: [^\n]*" first_error "${err}")
string(FIND "${first_error}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "first error of ${SOURCE} is\n  ${first_error}\nexpected it to contain\n  ${EXPECT}\nfull output:\n${err}")
endif()
message(STATUS "rejected as expected: ${first_error}")
