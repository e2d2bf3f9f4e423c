# svr_cil: the conditional-imitation-learning network shared by the trainer and the policy
# service: input crop, commands, configuration, the libtorch network and loss, save/load and
# .npy export, single-thread inference, Grad-CAM maps, the training dataset, augmentation and the trainer.
# Only network.h, loss.h and model_io.h include torch; a user of inference.h or trainer.h
# compiles without torch's headers but links libtorch.
add_library(svr_cil STATIC
  src/augmentation.cpp
  src/command.cpp
  src/grad_cam.cpp
  src/inference.cpp
  src/input.cpp
  src/json_writer.cpp
  src/loss.cpp
  src/model_io.cpp
  src/network.cpp
  src/network_config.cpp
  src/npy_export.cpp
  src/post_processing.cpp
  src/side_file.cpp
  src/trainer.cpp
  src/training_dataset.cpp
)
add_library(svr::cil ALIAS svr_cil)
target_include_directories(svr_cil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_cil PRIVATE ${SVR_WARNING_FLAGS})
target_link_libraries(svr_cil
  PUBLIC svr_base svr_scenario opencv_core ${TORCH_LIBRARIES}
  PRIVATE opencv_imgproc opencv_imgcodecs
)
# The commit a trained model's side file names: the source tree's HEAD when CMake configured
# the build (re-run cmake after committing for it to follow).
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE svr_cil_git_commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_source_files_properties(src/trainer.cpp PROPERTIES COMPILE_DEFINITIONS "SVR_GIT_COMMIT=\"${svr_cil_git_commit}\"")
