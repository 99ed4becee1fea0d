#include "og/perception/default_text_encoder.hpp"

#include <cstdlib>

#include "og/core/error.hpp"
#include "og/core/resources.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/perception/table_text_encoder.hpp"
#include "text_normalize.hpp"

// OG_DEFAULT_DATA_DIR (CMake): the shared data folder beside the source tree.
#ifndef OG_DEFAULT_DATA_DIR
#define OG_DEFAULT_DATA_DIR ""
#endif

namespace og {

std::filesystem::path defaultDataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR"); env && *env) return env;
  if (const auto exe = runningProgram(); !exe.empty()) {
    std::error_code ec;
    const auto installed = exe.parent_path().parent_path() / "share/octree-graph/data";
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return OG_DEFAULT_DATA_DIR;
}

TextEncoderKind parseTextEncoderKind(const std::string& text) {
  const std::string t = detail::normalizeText(text);
  if (t == "auto") return TextEncoderKind::Auto;
  if (t == "table" || t == "clip table" || t == "clip") return TextEncoderKind::ClipTable;
  if (t == "hash") return TextEncoderKind::Hash;
  throw InputError("unknown text encoder '" + text + "' (expected auto, table or hash)");
}

namespace {

// Auto: the CLIP table when the data folder has it, else the hash encoder.
TextEncoderKind resolveKind(TextEncoderKind kind, const std::filesystem::path& data_dir) {
  if (kind != TextEncoderKind::Auto) return kind;
  return TableTextEncoder::haveClipScanNet200(data_dir) ? TextEncoderKind::ClipTable
                                                        : TextEncoderKind::Hash;
}

}  // namespace

std::unique_ptr<TextEncoder> makeTextEncoder(TextEncoderKind kind,
                                             const std::filesystem::path& data_dir) {
  kind = resolveKind(kind, data_dir);
  if (kind == TextEncoderKind::Hash) return std::make_unique<HashTextEncoder>();
  if (!TableTextEncoder::haveClipScanNet200(data_dir))
    throw InputError(data_dir, "no CLIP table (clip/scannet200_text_features_vitb.npy and "
                               "scannet-meta/scannet200_classes.tsv)");
  TableTextEncoderOptions options;
  options.unknown = UnknownText::KnownPhrases;
  return std::make_unique<TableTextEncoder>(TableTextEncoder::clipScanNet200(data_dir, options));
}

std::string textEncoderReason(TextEncoderKind kind, const std::filesystem::path& data_dir) {
  if (kind != TextEncoderKind::Auto) return "asked for";
  if (resolveKind(kind, data_dir) == TextEncoderKind::ClipTable)
    return "the CLIP table under " + data_dir.string();
  return "no CLIP table under " + data_dir.string() +
         " (clip/scannet200_text_features_vitb.npy): the hash encoder, which matches words only "
         "exactly; give --data DIR or $OG_DATA_DIR";
}

TextEncoderRegistry& textEncoders() {
  static TextEncoderRegistry registry = [] {
    TextEncoderRegistry r("text encoder");
    r.add({"hash", '-', "hash-<dim>", [](const std::string& digits, const std::filesystem::path&) {
             HashTextEncoderConfig config;
             if (digits.empty()) return std::unique_ptr<TextEncoder>(std::make_unique<HashTextEncoder>(config));
             try {
               std::size_t used = 0;
               config.dim = std::stoul(digits, &used);
               if (used != digits.size() || config.dim == 0) throw std::invalid_argument(digits);
             } catch (const std::exception&) {
               throw InputError("unknown text encoder 'hash-" + digits + "' (the dimension must be a positive integer)");
             }
             return std::unique_ptr<TextEncoder>(std::make_unique<HashTextEncoder>(config));
           }});
    r.add({"table", ':', "table:scannet200_text_features_vitb",
           [](const std::string& table, const std::filesystem::path& data_dir) {
             if (!table.empty() && table != "scannet200_text_features_vitb")
               throw InputError("unknown text encoder 'table:" + table +
                                "' (the CLIP table this program reads is table:scannet200_text_features_vitb)");
             return makeTextEncoder(TextEncoderKind::ClipTable, data_dir);
           }});
    r.add({"torchscript", ':', "torchscript:<model dir>",
           [](const std::string& model, const std::filesystem::path&) {
             return std::unique_ptr<TextEncoder>(std::make_unique<TorchScriptTextEncoder>(model));
           }});
    return r;
  }();
  return registry;
}

std::unique_ptr<TextEncoder> makeTextEncoderNamed(const std::string& name,
                                                  const std::filesystem::path& data_dir) {
  return textEncoders().make(name, data_dir);
}

}  // namespace og
