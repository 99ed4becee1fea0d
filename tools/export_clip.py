#!/usr/bin/env python3
"""Export an open_clip model for octree-graph: two TorchScript files, the BPE vocabulary and clip.json.

Run this on your own machine, where PyTorch and open_clip are installed (octree-graph itself
needs neither Python nor these packages at run time):

    pip install torch open_clip_torch
    python3 tools/export_clip.py --model ViT-B-32 --pretrained openai --out models/clip-vit-b32
    octree-graph perceive my_scan --clip models/clip-vit-b32 --out my_scan/perception

The folder then holds image.pt (float (B,3,S,S) normalised pixels -> (B,D) embeddings),
text.pt (int64 (B,L) CLIP tokens -> (B,D)), bpe_simple_vocab_16e6.txt.gz and clip.json
(image size, mean/std, context length, embedding size). See docs/perception-models.md.
"""
import argparse
import json
import os
import shutil
import sys


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", default="ViT-B-32", help="open_clip architecture (default ViT-B-32)")
    p.add_argument("--pretrained", default="openai", help="open_clip weights tag (default openai)")
    p.add_argument("--out", required=True, help="output folder (created)")
    p.add_argument("--device", default="cpu", help="device used while tracing (default cpu)")
    p.add_argument("--no-check", action="store_true",
                   help="skip comparing the traced models with the eager ones")
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    try:
        import torch
        import open_clip
    except ImportError as e:
        sys.exit(f"export_clip.py needs PyTorch and open_clip (pip install torch open_clip_torch): {e}")

    model, _, _ = open_clip.create_model_and_transforms(args.model, pretrained=args.pretrained,
                                                        device=args.device)
    model.eval()
    tokenizer = open_clip.get_tokenizer(args.model)

    size = model.visual.image_size
    size = size[0] if isinstance(size, (tuple, list)) else int(size)
    mean = list(getattr(model.visual, "image_mean", None) or open_clip.OPENAI_DATASET_MEAN)
    std = list(getattr(model.visual, "image_std", None) or open_clip.OPENAI_DATASET_STD)
    context = int(getattr(model, "context_length", 77))

    class ImageTower(torch.nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, x):
            return self.m.encode_image(x)

    class TextTower(torch.nn.Module):
        def __init__(self, m):
            super().__init__()
            self.m = m

        def forward(self, tokens):
            return self.m.encode_text(tokens)

    os.makedirs(args.out, exist_ok=True)
    image_example = torch.randn(2, 3, size, size, device=args.device)
    text_example = tokenizer(["a photo of a chair", "a table"]).to(args.device)
    with torch.no_grad():
        image = torch.jit.trace(ImageTower(model), image_example, check_trace=False)
        text = torch.jit.trace(TextTower(model), text_example, check_trace=False)
        if not args.no_check:
            for traced, eager, x in ((image, model.encode_image, image_example),
                                     (text, model.encode_text, text_example)):
                diff = (traced(x) - eager(x)).abs().max().item()
                if diff > 1e-4:
                    sys.exit(f"traced model differs from the eager one by {diff}")
        dim = int(image(image_example[:1]).shape[-1])
    image.cpu().save(os.path.join(args.out, "image.pt"))
    text.cpu().save(os.path.join(args.out, "text.pt"))

    vocab = os.path.join(os.path.dirname(open_clip.__file__), "bpe_simple_vocab_16e6.txt.gz")
    shutil.copyfile(vocab, os.path.join(args.out, "bpe_simple_vocab_16e6.txt.gz"))
    info = {
        "name": f"{args.model}/{args.pretrained}",
        "image_model": "image.pt",
        "text_model": "text.pt",
        "vocabulary": "bpe_simple_vocab_16e6.txt.gz",
        "image_size": size,
        "mean": mean,
        "std": std,
        "context_length": context,
        "embed_dim": dim,
        "normalize": True,
    }
    with open(os.path.join(args.out, "clip.json"), "w") as f:
        json.dump(info, f, indent=2)
    print(f"wrote {args.out}: {info['name']}, {size}x{size} images, {dim}-d embeddings")


if __name__ == "__main__":
    main(sys.argv[1:])
