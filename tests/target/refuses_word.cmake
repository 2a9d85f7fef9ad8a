# Runs a board image with words it must refuse (cmake -P, from tests/target/CMakeLists.txt and
# tests/hil/CMakeLists.txt): RUN (qemu-run.sh), MACHINE, IMAGE, WORDS (the words,
# space-separated), WORD (the one it must name). Passes when the image exits non-zero (STATUS
# when given, e.g. 64) with exactly one line of output that matches EXPECT (default
# "unknown word '<WORD>'"; EXPECT is a regular expression), and ran no case.
separate_arguments(words UNIX_COMMAND "${WORDS}")
if(NOT DEFINED EXPECT)
  set(EXPECT "unknown word '${WORD}'")
endif()
execute_process(COMMAND ${RUN} ${MACHINE} ${IMAGE} ${words}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(STRIP "${out}" out_stripped)
string(REGEX MATCHALL "\n" newlines "${out_stripped}")
list(LENGTH newlines extra_lines)
if(rc EQUAL 0 OR (DEFINED STATUS AND NOT rc EQUAL STATUS) OR NOT extra_lines EQUAL 0
   OR NOT out_stripped MATCHES "${EXPECT}" OR out_stripped MATCHES "RUN")
  message(FATAL_ERROR "words ${WORDS}: status ${rc}, output:\n${out}${err}\n"
                      "(wanted a non-zero status ${STATUS} and one line matching '${EXPECT}')")
endif()
message(STATUS "words ${WORDS}: status ${rc}: ${out_stripped}")
