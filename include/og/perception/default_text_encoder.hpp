#pragma once
// Choosing a text encoder: the real CLIP table when the shared data has it, else the hash encoder.
#include <filesystem>
#include <memory>
#include <string>

#include "og/core/registry.hpp"
#include "og/perception/text_encoder.hpp"

namespace og {

/// Which text encoder to build.
enum class TextEncoderKind {
  Auto,       ///< ClipTable when its files exist under the data folder, else Hash
  ClipTable,  ///< TableTextEncoder::clipScanNet200 (InputError when the files are missing)
  Hash        ///< HashTextEncoder with default settings (512-d)
};

/// "auto", "table"/"clip-table", "hash" → kind; anything else throws InputError.
TextEncoderKind parseTextEncoderKind(const std::string& text);

/// Builds the encoder of `kind`. The table is built with UnknownText::KnownPhrases so that it
/// encodes captions ("a brown wooden chair"), which name a class among other words.
std::unique_ptr<TextEncoder> makeTextEncoder(TextEncoderKind kind,
                                             const std::filesystem::path& data_dir);

/// The shared data folder (the CLIP table, ScanNet class tables) when none is given: $OG_DATA_DIR,
/// else <prefix>/share/octree-graph/data beside the running program's <prefix>/bin when it
/// exists (an installed program), else the folder the library was built with (the source
/// tree's ../shared/data), which may not exist.
std::filesystem::path defaultDataDir();

/// Why makeTextEncoder(kind, data_dir) builds the encoder it does, for a command's output:
/// "asked for", "the CLIP table under DIR", or, when Auto finds no table, that the hash encoder
/// is used instead and where the table was looked for.
std::string textEncoderReason(TextEncoderKind kind, const std::filesystem::path& data_dir);

/// Text encoders by the names they record (perception/oracle.json, a graph's metadata), each made
/// from that name and the data folder: "hash-<dim>", the CLIP table's
/// "table:scannet200_text_features_vitb" and "torchscript:<model dir>" (TorchScriptTextEncoder,
/// clip_model.hpp). A program adds its own encoder here to read files that name it.
using TextEncoderRegistry = Registry<std::unique_ptr<TextEncoder>, const std::filesystem::path&>;
TextEncoderRegistry& textEncoders();

/// The encoder whose name() is `name`: textEncoders().make(name, data_dir). Throws InputError
/// for other names or when the table's files are missing under data_dir.
std::unique_ptr<TextEncoder> makeTextEncoderNamed(const std::string& name,
                                                  const std::filesystem::path& data_dir);

}  // namespace og
