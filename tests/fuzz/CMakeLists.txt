# One libFuzzer executable per outside input; tests/fuzz/run_fuzzers runs them.
foreach(target job_json urdf gtsplib moveit_scene)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_job_json PRIVATE taskseq_service)
target_link_libraries(fuzz_urdf PRIVATE taskseq_model)
target_link_libraries(fuzz_gtsplib PRIVATE taskseq_gtsp)
target_link_libraries(fuzz_moveit_scene PRIVATE taskseq_model)
