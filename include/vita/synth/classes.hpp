#pragma once
/// @file
/// The semantic classes of the synthetic world (GOOSE-like) and their traversability.
///
/// The training remapping follows the paper (Sec. IV-A, Datasets): classes of the categories
/// road, drivable vegetation and terrain are positive, all others negative, so grass on a steep
/// hillside is *positive*. Two positive classes are `borderline` (high grass, mud): annotators
/// disagree on them (see labels.hpp).
///
/// @code
/// auto positive = vita::synth::class_table()[id].traversable;
/// @endcode

#include <array>
#include <cstdint>
#include <string_view>

namespace vita::synth {

/// Semantic class id, stored as one byte per pixel in the label PNGs.
enum class semantic_class : std::uint8_t {
    unlabelled = 0,
    asphalt = 1,      ///< paved path (park biome)
    dirt_trail = 2,   ///< carved trail / dirt road
    low_grass = 3,    ///< drivable vegetation
    high_grass = 4,   ///< drivable vegetation, borderline
    soil = 5,         ///< bare terrain
    snow = 6,         ///< terrain covered in snow
    mud = 7,          ///< terrain, borderline (rim of a pond)
    rock = 8,         ///< elevated obstacle
    bush = 9,         ///< elevated obstacle
    tree_trunk = 10,  ///< elevated obstacle
    tree_crown = 11,  ///< elevated obstacle
    water = 12,
    sky = 13,
};

/// Number of classes (ids are 0 … class_count − 1).
inline constexpr std::size_t class_count = 14;

/// One row of the class table.
struct class_info
{
    semantic_class id;
    std::string_view name;      ///< snake_case name
    std::string_view category;  ///< GOOSE-style category: road, drivable_vegetation, terrain, obstacle, vegetation, water, sky, void
    bool traversable;           ///< the paper's binary training remapping
    bool borderline;            ///< annotators may include or exclude it
    bool elevated_obstacle;     ///< an object standing on the ground (rock, bush, tree)
    std::array<std::uint8_t, 3> colour;  ///< display colour (sRGB) for visualisations
};

/// The class table, indexed by id.
inline const std::array<class_info, class_count>& class_table()
{
    using c = semantic_class;
    static const std::array<class_info, class_count> table{{
        {c::unlabelled, "unlabelled", "void", false, false, false, {0, 0, 0}},
        {c::asphalt, "asphalt", "road", true, false, false, {128, 64, 128}},
        {c::dirt_trail, "dirt_trail", "road", true, false, false, {190, 140, 90}},
        {c::low_grass, "low_grass", "drivable_vegetation", true, false, false, {120, 200, 60}},
        {c::high_grass, "high_grass", "drivable_vegetation", true, true, false, {60, 140, 40}},
        {c::soil, "soil", "terrain", true, false, false, {150, 100, 50}},
        {c::snow, "snow", "terrain", true, false, false, {235, 235, 250}},
        {c::mud, "mud", "terrain", true, true, false, {100, 70, 40}},
        {c::rock, "rock", "obstacle", false, false, true, {130, 130, 130}},
        {c::bush, "bush", "vegetation", false, false, true, {30, 100, 30}},
        {c::tree_trunk, "tree_trunk", "vegetation", false, false, true, {110, 60, 20}},
        {c::tree_crown, "tree_crown", "vegetation", false, false, true, {20, 70, 20}},
        {c::water, "water", "water", false, false, false, {40, 90, 200}},
        {c::sky, "sky", "sky", false, false, false, {140, 190, 255}},
    }};
    return table;
}

/// The row of `id` (ids beyond the table are `unlabelled`).
inline const class_info& info(std::uint8_t id) { return class_table()[id < class_count ? id : 0]; }

/// The row of `c`.
inline const class_info& info(semantic_class c) { return class_table()[static_cast<std::size_t>(c)]; }

}  // namespace vita::synth
