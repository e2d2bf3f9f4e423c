# CIL inference (the learned-policy issue): per-frame time of the full and the reduced network
# on one thread. Rewrites the "## CIL inference" section of docs/benchmarks.md with --write-docs.
add_executable(svr_bench_cil_inference bench_cil_inference.cpp)
target_link_libraries(svr_bench_cil_inference PRIVATE svr_cil svr_bench_support CLI11::CLI11)
target_compile_options(svr_bench_cil_inference PRIVATE ${SVR_WARNING_FLAGS})

# The paper's Table II: datasets, training and the closed-loop protocol for each dataset's
# model. Rewrites the "## Policy" section of docs/benchmarks.md with --write-docs.
if(TARGET svr_eval_policy AND TARGET svr_policy_cil)
  add_executable(svr_bench_policy bench_policy.cpp)
  target_link_libraries(svr_bench_policy PRIVATE svr_eval_policy svr_eval_camera svr_policy_cil svr_cil
                        svr_bench_support CLI11::CLI11)
  target_compile_options(svr_bench_policy PRIVATE ${SVR_WARNING_FLAGS})
endif()
