# Runs a board test image with words the runner must refuse (cmake -P, from
# tests/target/CMakeLists.txt): RUN (qemu-run.sh), MACHINE, IMAGE, WORDS (the words, space-separated), WORD (the
# one it must name). Passes when the image exits non-zero with exactly one line of output that
# names WORD, and ran no case.
separate_arguments(words UNIX_COMMAND "${WORDS}")
execute_process(COMMAND ${RUN} ${MACHINE} ${IMAGE} ${words}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(STRIP "${out}" out_stripped)
string(REGEX MATCHALL "\n" newlines "${out_stripped}")
list(LENGTH newlines extra_lines)
if(rc EQUAL 0 OR NOT extra_lines EQUAL 0 OR NOT out_stripped MATCHES "unknown word '${WORD}'"
   OR out_stripped MATCHES "RUN")
  message(FATAL_ERROR "words ${WORDS}: status ${rc}, output:\n${out}${err}\n"
                      "(wanted a non-zero status and one line naming '${WORD}')")
endif()
message(STATUS "words ${WORDS}: status ${rc}: ${out_stripped}")
