#include "og/perception/default_text_encoder.hpp"

#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/perception/table_text_encoder.hpp"
#include "text_normalize.hpp"

namespace og {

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

std::unique_ptr<TextEncoder> makeTextEncoderNamed(const std::string& name,
                                                  const std::filesystem::path& data_dir) {
  if (name.rfind("hash-", 0) == 0) {
    const std::string digits = name.substr(5);
    HashTextEncoderConfig config;
    try {
      std::size_t used = 0;
      config.dim = std::stoul(digits, &used);
      if (used != digits.size() || config.dim == 0) throw std::invalid_argument(name);
    } catch (const std::exception&) {
      throw InputError("unknown text encoder '" + name + "'");
    }
    return std::make_unique<HashTextEncoder>(config);
  }
  if (name.rfind("torchscript:", 0) == 0)
    return std::make_unique<TorchScriptTextEncoder>(name.substr(12));
  if (name == "table:scannet200_text_features_vitb")
    return makeTextEncoder(TextEncoderKind::ClipTable, data_dir);
  throw InputError("unknown text encoder '" + name +
                   "' (this program has hash-<dim>, table:scannet200_text_features_vitb and torchscript:<model dir>)");
}

}  // namespace og
