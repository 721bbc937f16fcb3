# The libFuzzer target (see fuzz_parsers.cpp); seed corpora are the folders beside this file, one
# per format. Built only with -DMIEN_FUZZ=ON (clang); scripts/fuzz runs it.
# It links the stage libraries (static: only the objects the parsers call are pulled in), so the
# one instrumented build that scripts/test makes serves both the sanitizer suite and the fuzzer.
add_executable(mien_fuzz fuzz_parsers.cpp)
target_link_libraries(mien_fuzz PRIVATE mien_anim mien_render mien_scenes mien_surface mien_core)
target_link_options(mien_fuzz PRIVATE -fsanitize=fuzzer)
