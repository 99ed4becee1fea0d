// The CLIP BPE vocabulary compiled in (third_party/clip/bpe_simple_vocab_16e6.txt.gz, OpenAI
// CLIP, MIT; the licence is beside it), so that a model folder needs none.
#include "og/core/embedded_file.hpp"
#include "og/perception/clip_tokenizer.hpp"

#ifndef OG_CLIP_VOCABULARY
#error "OG_CLIP_VOCABULARY must name the vocabulary file to compile in"
#endif

OG_EMBED_FILE(og_clip_vocabulary, OG_CLIP_VOCABULARY);

namespace og {

std::span<const unsigned char> builtinClipVocabulary() { return og_embedded(og_clip_vocabulary); }

}  // namespace og
