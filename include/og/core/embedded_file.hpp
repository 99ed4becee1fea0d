#pragma once
// Files compiled into the program (the viewer, CLIP's vocabulary): OG_EMBED_FILE(name, "path")
// at namespace scope has the assembler include the file byte for byte, and og_embedded(name)
// gives its bytes. The path is a string literal (a CMake compile definition, absolute).
#include <cstddef>
#include <span>

#define OG_EMBED_FILE(name, file)                                                            \
  __asm__(".pushsection .rodata\n.global " #name "_begin\n.hidden " #name "_begin\n.global " \
          #name "_end\n.hidden " #name "_end\n.balign 16\n" #name "_begin:\n.incbin \"" file  \
          "\"\n" #name "_end:\n.byte 0\n.popsection\n");                                     \
  extern "C" const unsigned char name##_begin[];                                             \
  extern "C" const unsigned char name##_end[]

/// The bytes of a file embedded with OG_EMBED_FILE(name, …).
#define og_embedded(name) \
  std::span<const unsigned char>(name##_begin, static_cast<std::size_t>(name##_end - name##_begin))
