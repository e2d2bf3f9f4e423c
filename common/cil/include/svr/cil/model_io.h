#pragma once

// A trained network on disk, and its weights for other tools. Includes torch.
//
// SaveModel(network, "policy.pt") writes two files:
//   policy.pt       torch::save archive of the module: every parameter and buffer by its
//                   state-dict name (svr/cil/network.h lists the names)
//   policy.pt.json  the side file (svr/cil/side_file.h): network config, architecture, input
//                   and commands, what the archive cannot say
// LoadModel reads the side file first (ReadSideFile checks it against this build), builds the
// network it describes, loads the archive and checks every tensor's shape against it.
//
// ExportNpy writes the weights for a PyTorch (or NumPy) user: one <name>.npy per float tensor
// (NumPy format 1.0: magic "\x93NUMPY", version 1 0, little-endian uint16 header length, an
// ASCII dict {'descr': '<f4', 'fortran_order': False, 'shape': (...), } padded with spaces
// to a multiple of 64 bytes and ended by '\n', then the values as float32 little-endian in C
// order) and index.json listing name, file, shape and kind (parameter | buffer) of each, plus
// the side file's content under "model". In Python:
//
//   index = json.load(open(folder + "/index.json"))
//   state = {t["name"]: torch.from_numpy(numpy.load(folder + "/" + t["file"])) for t in index["tensors"]}
//
// gives a state dict for a PyTorch module with the same names. The integer batch-norm
// counters (bnN.num_batches_tracked) are not exported: inference does not use them
// (index.json lists them under "skipped").

#include <stdexcept>
#include <string>

#include "svr/cil/network.h"
#include "svr/cil/network_config.h"
#include "svr/cil/side_file.h"

namespace svr::cil {

/// A model archive or export folder that cannot be written or read, or whose tensors do not
/// fit the side file's network. what() names the file.
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes @p network to @p model_path and its side file (see the file comment), replacing
/// both if present.
/// @throws ModelFileError naming the file that cannot be written.
void SaveModel(CilNetwork& network, const std::string& model_path);

/// As above, with the side file's `training` section from @p training (the trainer's output).
/// @throws ModelFileError naming the file that cannot be written.
void SaveModel(CilNetwork& network, const std::string& model_path, const TrainingInfo& training);

/// The network of the side file of @p model_path with the archive's weights, in eval mode.
/// @throws svr::ConfigError for a side file that is missing, not the format above, or whose
///   architecture, input or commands differ from this build's (naming key, line, the file's
///   value and this build's);
/// @throws ModelFileError for an archive that is missing, unreadable, lacks a tensor or holds
///   one of another shape (naming the tensor and both shapes).
CilNetwork LoadModel(const std::string& model_path);

/// Writes every float tensor of @p network as @p folder/<name>.npy and @p folder/index.json
/// (see the file comment). @p folder must not exist or be empty: an export never overwrites.
/// @throws ModelFileError naming the folder or file that cannot be created or written.
void ExportNpy(CilNetwork& network, const std::string& folder);

}  // namespace svr::cil
