# The case-parser fuzz target (scripts/fuzz.sh): clang's libFuzzer, with AddressSanitizer and UBSan on
# everything it links (the top-level CMakeLists adds -fsanitize=fuzzer-no-link to every target).
add_executable(fuzz_case_parser case_parser_fuzz.cc)
target_link_libraries(fuzz_case_parser PRIVATE rockcreep_coupling)
target_link_options(fuzz_case_parser PRIVATE -fsanitize=fuzzer)
