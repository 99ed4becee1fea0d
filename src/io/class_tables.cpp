#include "og/io/class_tables.hpp"

#include <array>

namespace og {

namespace {

constexpr auto H = ScanNet200Split::Head, C = ScanNet200Split::Common, T = ScanNet200Split::Tail;

constexpr std::array<BenchmarkClass, 40> kNyu40{{
    {1, "wall"}, {2, "floor"}, {3, "cabinet"}, {4, "bed"}, {5, "chair"}, {6, "sofa"}, {7, "table"},
    {8, "door"}, {9, "window"}, {10, "bookshelf"}, {11, "picture"}, {12, "counter"}, {13, "blinds"},
    {14, "desk"}, {15, "shelves"}, {16, "curtain"}, {17, "dresser"}, {18, "pillow"}, {19, "mirror"},
    {20, "floor mat"}, {21, "clothes"}, {22, "ceiling"}, {23, "books"}, {24, "refridgerator"},
    {25, "television"}, {26, "paper"}, {27, "towel"}, {28, "shower curtain"}, {29, "box"},
    {30, "whiteboard"}, {31, "person"}, {32, "night stand"}, {33, "toilet"}, {34, "sink"},
    {35, "lamp"}, {36, "bathtub"}, {37, "bag"}, {38, "otherstructure"}, {39, "otherfurniture"},
    {40, "otherprop"},
}};

constexpr std::array<BenchmarkClass, 20> kScanNet20{{
    {1, "wall"}, {2, "floor"}, {3, "cabinet"}, {4, "bed"}, {5, "chair"}, {6, "sofa"}, {7, "table"},
    {8, "door"}, {9, "window"}, {10, "bookshelf"}, {11, "picture"}, {12, "counter"}, {14, "desk"},
    {16, "curtain"}, {24, "refrigerator"}, {28, "shower curtain"}, {33, "toilet"}, {34, "sink"},
    {36, "bathtub"}, {39, "otherfurniture"},
}};

constexpr std::array<ScanNet200Class, 200> kScanNet200{{
    {1, "wall", H}, {2, "chair", H}, {3, "floor", H}, {4, "table", H}, {5, "door", H},
    {6, "couch", H}, {7, "cabinet", H}, {8, "shelf", H}, {9, "desk", H}, {10, "office chair", H},
    {11, "bed", H}, {13, "pillow", H}, {14, "sink", H}, {15, "picture", H}, {16, "window", H},
    {17, "toilet", H}, {18, "bookshelf", H}, {19, "monitor", H}, {21, "curtain", H},
    {22, "book", H}, {23, "armchair", H}, {24, "coffee table", H}, {26, "box", H},
    {27, "refrigerator", H}, {28, "lamp", H}, {29, "kitchen cabinet", H}, {31, "towel", H},
    {32, "clothes", H}, {33, "tv", H}, {34, "nightstand", H}, {35, "counter", H},
    {36, "dresser", H}, {38, "stool", H}, {39, "cushion", C}, {40, "plant", H}, {41, "ceiling", H},
    {42, "bathtub", H}, {44, "end table", C}, {45, "dining table", C}, {46, "keyboard", C},
    {47, "bag", C}, {48, "backpack", H}, {49, "toilet paper", C}, {50, "printer", C},
    {51, "tv stand", H}, {52, "whiteboard", H}, {54, "blanket", C}, {55, "shower curtain", H},
    {56, "trash can", H}, {57, "closet", H}, {58, "stairs", H}, {59, "microwave", C},
    {62, "stove", H}, {63, "shoe", C}, {64, "computer tower", C}, {65, "bottle", C}, {66, "bin", C},
    {67, "ottoman", C}, {68, "bench", C}, {69, "board", H}, {70, "washing machine", H},
    {71, "mirror", H}, {72, "copier", H}, {73, "basket", C}, {74, "sofa chair", H},
    {75, "file cabinet", H}, {76, "fan", C}, {77, "laptop", C}, {78, "shower", H}, {79, "paper", T},
    {80, "person", C}, {82, "paper towel dispenser", C}, {84, "oven", C}, {86, "blinds", H},
    {87, "rack", C}, {88, "plate", T}, {89, "blackboard", H}, {90, "piano", C}, {93, "suitcase", C},
    {95, "rail", C}, {96, "radiator", H}, {97, "recycling bin", H}, {98, "container", C},
    {99, "wardrobe", H}, {100, "soap dispenser", T}, {101, "telephone", C}, {102, "bucket", T},
    {103, "clock", T}, {104, "stand", C}, {105, "light", C}, {106, "laundry basket", C},
    {107, "pipe", C}, {110, "clothes dryer", H}, {112, "guitar", T},
    {115, "toilet paper holder", T}, {116, "seat", C}, {118, "speaker", T}, {120, "column", C},
    {121, "bicycle", C}, {122, "ladder", C}, {125, "bathroom stall", H}, {128, "shower wall", H},
    {130, "cup", T}, {131, "jacket", C}, {132, "storage bin", C}, {134, "coffee maker", C},
    {136, "dishwasher", C}, {138, "paper towel roll", T}, {139, "machine", C}, {140, "mat", C},
    {141, "windowsill", C}, {145, "bar", T}, {148, "toaster", T}, {154, "bulletin board", C},
    {155, "ironing board", T}, {156, "fireplace", C}, {157, "soap dish", T},
    {159, "kitchen counter", H}, {161, "doorframe", H}, {163, "toilet paper dispenser", T},
    {165, "mini fridge", C}, {166, "fire extinguisher", T}, {168, "ball", T}, {169, "hat", T},
    {170, "shower curtain rod", T}, {177, "water cooler", C}, {180, "paper cutter", T},
    {185, "tray", T}, {188, "shower door", C}, {191, "pillar", C}, {193, "ledge", C},
    {195, "toaster oven", T}, {202, "mouse", T}, {208, "toilet seat cover dispenser", T},
    {213, "furniture", C}, {214, "cart", C}, {221, "storage container", T}, {229, "scale", T},
    {230, "tissue box", T}, {232, "light switch", T}, {233, "crate", T}, {242, "power outlet", T},
    {250, "decoration", C}, {261, "sign", T}, {264, "projector", T}, {276, "closet door", C},
    {283, "vacuum cleaner", C}, {286, "candle", T}, {300, "plunger", T}, {304, "stuffed animal", T},
    {312, "headphones", T}, {323, "dish rack", C}, {325, "broom", T}, {331, "guitar case", T},
    {342, "range hood", C}, {356, "dustpan", T}, {370, "hair dryer", T}, {392, "water bottle", T},
    {395, "handicap bar", T}, {399, "purse", T}, {408, "vent", T}, {417, "shower floor", T},
    {488, "water pitcher", T}, {540, "mailbox", H}, {562, "bowl", T}, {570, "paper bag", T},
    {572, "alarm clock", T}, {581, "music stand", T}, {609, "projector screen", C},
    {748, "divider", C}, {776, "laundry detergent", T}, {1156, "bathroom counter", C},
    {1163, "object", H}, {1164, "bathroom vanity", H}, {1165, "closet wall", H},
    {1166, "laundry hamper", C}, {1167, "bathroom stall door", C}, {1168, "ceiling light", C},
    {1169, "trash bin", C}, {1170, "dumbbell", T}, {1171, "stair rail", H}, {1172, "tube", T},
    {1173, "bathroom cabinet", C}, {1174, "cd case", T}, {1175, "closet rod", T},
    {1176, "coffee kettle", T}, {1178, "structure", C}, {1179, "shower head", T},
    {1180, "keyboard piano", T}, {1181, "case of water bottles", T}, {1182, "coat rack", T},
    {1183, "storage organizer", C}, {1184, "folded chair", T}, {1185, "fire alarm", T},
    {1186, "power strip", T}, {1187, "calendar", T}, {1188, "poster", T}, {1189, "potted plant", C},
    {1190, "luggage", T}, {1191, "mattress", C},
}};

constexpr std::array<std::string_view, 102> kReplica{
    "other", "backpack", "base-cabinet", "basket", "bathtub", "beam", "beanbag", "bed", "bench",
    "bike", "bin", "blanket", "blinds", "book", "bottle", "box", "bowl", "camera", "cabinet",
    "candle", "chair", "chopping-board", "clock", "cloth", "clothing", "coaster", "comforter",
    "computer-keyboard", "cup", "cushion", "curtain", "ceiling", "cooktop", "countertop", "desk",
    "desk-organizer", "desktop-computer", "door", "exercise-ball", "faucet", "floor", "handbag",
    "hair-dryer", "handrail", "indoor-plant", "knife-block", "kitchen-utensil", "lamp", "laptop",
    "major-appliance", "mat", "microwave", "monitor", "mouse", "nightstand", "pan", "panel",
    "paper-towel", "phone", "picture", "pillar", "pillow", "pipe", "plant-stand", "plate", "pot",
    "rack", "refrigerator", "remote-control", "scarf", "sculpture", "shelf", "shoe", "shower-stall",
    "sink", "small-appliance", "sofa", "stair", "stool", "switch", "table", "table-runner",
    "tablet", "tissue-paper", "toilet", "toothbrush", "towel", "tv-screen", "tv-stand", "umbrella",
    "utensil-holder", "vase", "vent", "wall", "wall-cabinet", "wall-plug", "wardrobe", "window",
    "rug", "logo", "bag", "set-of-clothing",
};

}  // namespace

std::span<const BenchmarkClass> nyu40Classes() { return kNyu40; }
std::span<const BenchmarkClass> scanNet20Classes() { return kScanNet20; }
std::span<const ScanNet200Class> scanNet200Classes() { return kScanNet200; }
std::span<const std::string_view> replicaClassNames() { return kReplica; }

std::string_view nyu40ClassName(std::uint32_t nyu40_id) {
  if (nyu40_id == 0 || nyu40_id > kNyu40.size()) return {};
  return kNyu40[nyu40_id - 1].name;
}

}  // namespace og
