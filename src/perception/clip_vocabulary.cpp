// The CLIP BPE vocabulary compiled in (third_party/clip/bpe_simple_vocab_16e6.txt.gz, OpenAI
// CLIP, MIT; the licence is beside it), so that a model folder needs none.
#include "og/perception/clip_tokenizer.hpp"

#ifndef OG_CLIP_VOCABULARY
#error "OG_CLIP_VOCABULARY must name the vocabulary file to compile in"
#endif

__asm__(".pushsection .rodata\n"
        ".global og_clip_vocabulary_begin\n"
        ".hidden og_clip_vocabulary_begin\n"
        ".global og_clip_vocabulary_end\n"
        ".hidden og_clip_vocabulary_end\n"
        ".balign 16\n"
        "og_clip_vocabulary_begin:\n"
        ".incbin \"" OG_CLIP_VOCABULARY "\"\n"
        "og_clip_vocabulary_end:\n"
        ".byte 0\n"
        ".popsection\n");

extern "C" {
extern const unsigned char og_clip_vocabulary_begin[], og_clip_vocabulary_end[];
}

namespace og {

std::span<const unsigned char> builtinClipVocabulary() {
  return {og_clip_vocabulary_begin,
          static_cast<std::size_t>(og_clip_vocabulary_end - og_clip_vocabulary_begin)};
}

}  // namespace og
