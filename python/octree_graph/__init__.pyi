# Type stubs of octree_graph (the pybind11 module _octree_graph); docs/python.md.
from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
StrPath = Union[str, PathLike[str]]
Points = npt.ArrayLike  # (n, 3) or (3,)

class InputError(ValueError):
    """Bad input: the message `octree-graph` prints after "error: " (the file and the problem)."""

class OctreeGraph:
    @staticmethod
    def load(path: StrPath) -> OctreeGraph: ...
    def save(self, path: StrPath) -> None: ...
    def __len__(self) -> int: ...
    @property
    def ids(self) -> npt.NDArray[np.uint32]: ...
    @property
    def labels(self) -> list[str]: ...
    @property
    def captions(self) -> list[str]: ...
    @property
    def confidences(self) -> npt.NDArray[np.float32]: ...
    @property
    def centres(self) -> npt.NDArray[np.float32]: ...
    @property
    def boxes(self) -> npt.NDArray[np.float32]: ...
    @property
    def vertex_counts(self) -> npt.NDArray[np.uint32]: ...
    @property
    def features(self) -> npt.NDArray[np.float32]: ...
    @property
    def caption_features(self) -> npt.NDArray[np.float32]: ...
    @property
    def edges(self) -> npt.NDArray[np.uint32]: ...
    @property
    def edge_relations(self) -> list[list[str]]: ...
    @property
    def edge_distances(self) -> npt.NDArray[np.float32]: ...
    @property
    def metadata(self) -> dict[str, Any]: ...
    def find_node(self, id: int) -> Optional[int]: ...
    def occupied(self, points: Points) -> npt.NDArray[np.bool_]: ...
    def node_at(self, points: Points) -> npt.NDArray[np.int32]: ...
    def nearest_node(self, points: Points) -> npt.NDArray[np.int32]: ...
    def raycast(
        self, origins: Points, directions: Points, max_distance: float = ...
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int32]]: ...

class InstanceMap:
    @staticmethod
    def load(path: StrPath) -> InstanceMap: ...
    def save(self, path: StrPath) -> None: ...
    def __len__(self) -> int: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def labels(self) -> list[str]: ...
    def vertices(self, index: int) -> npt.NDArray[np.uint32]: ...
    @property
    def features(self) -> npt.NDArray[np.float32]: ...

class Answer:
    index: int
    id: int
    label: str
    score: float
    semantic: float
    fit: float
    holds: bool
    anchor_ids: list[int]
    @property
    def box(self) -> npt.NDArray[np.float32]: ...

class Path:
    @property
    def found(self) -> bool: ...
    @property
    def reason(self) -> str: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def length(self) -> float: ...
    @property
    def algorithm(self) -> str: ...
    @property
    def nodes_expanded(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def goal_node(self) -> Optional[int]: ...
    def to_dict(self) -> dict[str, Any]: ...

class Scene:
    def __init__(
        self,
        graph: OctreeGraph,
        *,
        encoder: str = "auto",
        data_dir: Optional[StrPath] = None,
        planner: Optional[dict[str, Any]] = None,
        llm_config: Optional[StrPath] = None,
    ) -> None: ...
    @property
    def graph(self) -> OctreeGraph: ...
    @property
    def encoder(self) -> str: ...
    @property
    def encoder_reason(self) -> str: ...
    def query(self, text: str, top_k: int = 5) -> list[Answer]: ...
    def query_dict(self, text: str, top_k: int = 5) -> dict[str, Any]: ...
    def plan(
        self,
        start: Points,
        goal: Optional[Points] = None,
        *,
        node: Optional[int] = None,
        text: Optional[str] = None,
        algorithm: Optional[str] = None,
    ) -> Path: ...

class SceneBuild:
    @property
    def graph(self) -> OctreeGraph: ...
    @property
    def instances(self) -> InstanceMap: ...
    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def scene_name(self) -> str: ...
    @property
    def text_encoder(self) -> str: ...
    @property
    def points(self) -> npt.NDArray[np.float32]: ...
    @property
    def vertex_visibility(self) -> npt.NDArray[np.uint32]: ...
    @property
    def instance_classes(self) -> npt.NDArray[np.uint32]: ...
    @property
    def instance_scores(self) -> npt.NDArray[np.float64]: ...
    @property
    def vertex_labels(self) -> npt.NDArray[np.int32]: ...
    def write(self, out: StrPath) -> dict[str, Any]: ...
    def evaluate(self, gt: StrPath, *, protocol: str = "paper") -> dict[str, Any]: ...

def build_scene(
    dataset: StrPath,
    *,
    perception: Optional[str] = None,
    preset: Optional[str] = None,
    config: Union[None, dict[str, Any], StrPath] = None,
    stride: Union[None, int, str] = None,  # "auto" or N; None = auto (5 with the authors presets)
    vocabulary: Optional[str] = None,
    encoder: Optional[str] = None,
    data_dir: Optional[StrPath] = None,
    clip: Optional[StrPath] = None,
    protocol: Optional[str] = None,
    quiet: bool = True,
    progress: Optional[Callable[[str, int, int, bool], None]] = None,
) -> SceneBuild: ...
def build_scene_from_arrays(
    depth: npt.ArrayLike,
    poses: npt.ArrayLike,
    intrinsics: npt.ArrayLike,
    masks: Sequence[npt.ArrayLike],
    features: Sequence[npt.ArrayLike],
    *,
    scores: Optional[Sequence[npt.ArrayLike]] = None,
    color: Optional[npt.ArrayLike] = None,
    points: Optional[Points] = None,
    frame_ids: Optional[list[str]] = None,
    name: str = "arrays",
    stride: int = 1,
    depth_scale: float = 1000.0,
    preset: Optional[str] = None,
    config: Union[None, dict[str, Any], StrPath] = None,
    vocabulary: Optional[str] = None,
    encoder: Optional[str] = None,
    data_dir: Optional[StrPath] = None,
    protocol: Optional[str] = None,
    quiet: bool = True,
    progress: Optional[Callable[[str, int, int, bool], None]] = None,
) -> SceneBuild: ...

class Dataset:
    @property
    def format(self) -> str: ...
    @property
    def path(self) -> str: ...
    def __len__(self) -> int: ...
    @property
    def intrinsics(self) -> npt.NDArray[np.float64]: ...
    @property
    def poses(self) -> npt.NDArray[np.float64]: ...
    def frame_id(self, index: int) -> str: ...
    def depth(self, index: int) -> npt.NDArray[np.float32]: ...
    def color(self, index: int) -> npt.NDArray[np.uint8]: ...
    @property
    def points(self) -> npt.NDArray[np.float32]: ...

def load_ground_truth(path: StrPath, scene: str = "") -> dict[str, Any]: ...
def evaluate_instances(
    masks: Sequence[npt.ArrayLike],
    classes: npt.ArrayLike,
    scores: npt.ArrayLike,
    gt_instance: npt.ArrayLike,
    *,
    gt_semantic: Optional[npt.ArrayLike] = None,
    table: str = "scannet200",
    config: Optional[dict[str, Any]] = None,
) -> dict[str, Any]: ...
def evaluate_semantic(
    predicted: npt.ArrayLike,
    gt: npt.ArrayLike,
    *,
    positions: Optional[Points] = None,
    table: str = "scannet20",
    config: Optional[dict[str, Any]] = None,
) -> dict[str, Any]: ...
def evaluate_instance_files(
    pred: StrPath,
    gt: Optional[StrPath] = None,
    *,
    gt_instance: Optional[StrPath] = None,
    gt_semantic: Optional[StrPath] = None,
    classes: str = "",
    scenes: Sequence[str] = (),
    config: Optional[dict[str, Any]] = None,
) -> dict[str, Any]: ...
def evaluate_semantic_files(
    pred: StrPath,
    gt: Optional[StrPath] = None,
    *,
    gt_semantic: Optional[StrPath] = None,
    positions: Optional[StrPath] = None,
    scene: str = "",
    classes: str = "",
    protocol: str = "paper",
    config: Optional[dict[str, Any]] = None,
) -> dict[str, Any]: ...
def evaluate_retrieval(
    graph: OctreeGraph,
    gt: StrPath,
    *,
    encoder: str = "auto",
    data_dir: Optional[StrPath] = None,
    generator: Optional[dict[str, Any]] = None,
) -> dict[str, Any]: ...
def evaluate_planning(
    graph: OctreeGraph, gt: StrPath, *, config: Optional[dict[str, Any]] = None, cloud: Optional[Points] = None
) -> dict[str, Any]: ...
def open_dataset(folder: StrPath, *, stride: int = 1) -> Dataset: ...
def read_perception(
    folder: StrPath, frame_id: str
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
def tqdm_progress(tqdm: Any = None) -> Callable[[str, int, int, bool], None]: ...
def synth_scan(
    out: StrPath,
    *,
    preset: str = "small",
    seed: int = 1,
    frames: Optional[int] = None,
    config: Optional[dict[str, Any]] = None,
    noise: bool = False,
    perception: bool = True,
    encoder: str = "auto",
    data_dir: Optional[StrPath] = None,
) -> dict[str, Any]: ...
def scene_name_of(folder: StrPath) -> str: ...
