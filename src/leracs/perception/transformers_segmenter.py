"""Optional segmenter: an open-vocabulary detector plus SAM through Hugging Face transformers.

The detector (OWLv2 or OWL-ViT, any ``AutoModelForZeroShotObjectDetection`` of that
family) boxes each label's words; SAM turns
each box into a mask (without a SAM model the box itself is the mask). Models load ONLY
from a local directory (``save_pretrained`` output) or the local Hugging Face cache
(``local_files_only=True``): nothing is downloaded at run time. torch and transformers are
imported when the segmenter is built, so the base install does not need them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.errors import SegmenterError
from leracs.perception.segmenter import Segment, box_of, label_text

DEFAULT_DETECTOR = "google/owlv2-base-patch16-ensemble"
DEFAULT_SAM = "facebook/sam-vit-base"
INSTALL_HINT = "pip install 'torch>=2.2' 'transformers>=5.0'"


def _weights_hint(model: str) -> str:
    return (
        f"put a saved model directory at that path, or fill the local Hugging Face cache (HF_HOME) "
        f"on a machine with internet (`hf download {model}`); LERACS never downloads weights"
    )


class TransformersSegmenter:
    """Grounds labels with *detector_model* and masks them with *segmenter_model* (or None)."""

    name = "transformers"

    def __init__(
        self,
        detector_model: str | Path = DEFAULT_DETECTOR,
        segmenter_model: str | Path | None = DEFAULT_SAM,
        *,
        box_threshold: float = 0.1,
        device: str = "cpu",
        cache_dir: Path | None = None,
    ) -> None:
        try:
            import torch
            import transformers
        except ImportError:
            raise SegmenterError(
                f"the transformers segmenter needs torch and transformers: {INSTALL_HINT}"
            ) from None
        self._torch = torch
        self.box_threshold = box_threshold
        self.device = device
        self.detector_id = str(detector_model)
        self.detector, self.detector_processor = _load(
            transformers, "AutoModelForZeroShotObjectDetection", detector_model, cache_dir
        )
        self.detector.to(device).eval()
        self.model_type = str(getattr(self.detector.config, "model_type", ""))
        if self.model_type not in ("owlv2", "owlvit"):
            raise SegmenterError(
                f"{self.detector_id} is a {self.model_type or 'unknown'} model; the transformers "
                "segmenter takes OWLv2 or OWL-ViT detectors"
            )
        self.sam: Any = None
        self.sam_processor: Any = None
        if segmenter_model is not None:
            self.sam, self.sam_processor = _load(transformers, "SamModel", segmenter_model, cache_dir)
            self.sam.to(device).eval()

    def segment(self, frame: Frame, labels: Sequence[str]) -> list[Segment]:
        """At most one segment per label: the best box of its words, masked by SAM."""
        texts = [label_text(label) for label in labels]
        if not texts:
            return []
        boxes = self._detect(frame.rgb, texts)
        chosen = [(i, box, score) for i, (box, score) in boxes.items()]
        if not chosen:
            return []
        masks = self._masks(frame.rgb, [box for _, box, _ in chosen])
        out: list[Segment] = []
        for (i, _box, score), mask in zip(chosen, masks, strict=True):
            tight = box_of(mask)
            if tight is None:
                continue
            out.append(Segment(label=labels[i], mask=mask, box_xyxy=tight, score=round(float(score), 4)))
        return sorted(out, key=lambda s: labels.index(s.label))

    # ---- detector ----------------------------------------------------------------
    def _detect(self, rgb: np.ndarray, texts: list[str]) -> dict[int, tuple[np.ndarray, float]]:
        """Best box (x0, y0, x1, y1) px and score per text index."""
        torch = self._torch
        height, width = rgb.shape[:2]
        processor = self.detector_processor
        # OWL text towers take a fixed number of tokens (16 for the released models).
        length = int(getattr(self.detector.config.text_config, "max_position_embeddings", 16))
        inputs = processor(
            text=[texts], images=rgb, return_tensors="pt", padding="max_length",
            truncation=True, max_length=length,
        ).to(self.device)
        with torch.no_grad():
            outputs = self.detector(**inputs)
        # OWLv2 pads the image to a square before predicting; OWL-ViT stretches it.
        side = max(height, width)
        target = (side, side) if self.model_type == "owlv2" else (height, width)
        result = processor.post_process_grounded_object_detection(
            outputs, threshold=self.box_threshold, target_sizes=[target], text_labels=[texts]
        )[0]
        found = [int(i) for i in result["labels"]]
        best: dict[int, tuple[np.ndarray, float]] = {}
        scores = result["scores"].detach().cpu().numpy()
        all_boxes = result["boxes"].detach().cpu().numpy()
        for index, score, box in zip(found, scores, all_boxes, strict=True):
            if index < 0:
                continue
            clipped = np.clip(box, [0, 0, 0, 0], [width - 1, height - 1, width - 1, height - 1])
            if clipped[2] <= clipped[0] or clipped[3] <= clipped[1]:
                continue
            if index not in best or float(score) > best[index][1]:
                best[index] = (clipped, float(score))
        return best

    # ---- masks -------------------------------------------------------------------
    def _masks(self, rgb: np.ndarray, boxes: list[np.ndarray]) -> list[np.ndarray]:
        height, width = rgb.shape[:2]
        if self.sam is None:
            return [_box_mask(box, height, width) for box in boxes]
        torch = self._torch
        processor = self.sam_processor
        inputs = processor(
            images=rgb, input_boxes=[[[float(v) for v in box] for box in boxes]], return_tensors="pt"
        ).to(self.device)
        with torch.no_grad():
            outputs = self.sam(**inputs, multimask_output=False)
        masks = processor.image_processor.post_process_masks(
            outputs.pred_masks.cpu(), inputs["original_sizes"].cpu(), inputs["reshaped_input_sizes"].cpu()
        )[0]
        return [np.asarray(m[0].numpy(), dtype=bool) for m in masks]


def _load(transformers: Any, model_class: str, model: str | Path, cache_dir: Path | None) -> tuple[Any, Any]:
    """(model, processor) of *model* from a local directory or the local cache only."""
    source = str(model)
    path = Path(source).expanduser()
    if path.exists():
        source = str(path)
    elif source.startswith((".", "/", "~")):
        raise SegmenterError(f"model directory {path} does not exist; {_weights_hint(source)}")
    options: dict[str, Any] = {"local_files_only": True}
    if cache_dir is not None:
        options["cache_dir"] = str(cache_dir)
    try:
        loaded = getattr(transformers, model_class).from_pretrained(source, **options)
        processor_class = "SamProcessor" if model_class == "SamModel" else "AutoProcessor"
        processor = getattr(transformers, processor_class).from_pretrained(source, **options)
    except (OSError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SegmenterError(f"cannot load {source!r} locally ({first[:160]}); {_weights_hint(source)}") from None
    return loaded, processor


def _box_mask(box: np.ndarray, height: int, width: int) -> np.ndarray:
    mask = np.zeros((height, width), bool)
    x0, y0, x1, y1 = (round(float(v)) for v in box)
    mask[max(0, y0) : min(height, y1 + 1), max(0, x0) : min(width, x1 + 1)] = True
    return mask
