#pragma once
/// @file
/// Class remaps by name: a dataset's own class table (id, name) and a remap file that gives
/// each class name its value (1 traversable, 0 not, 255 ignore) make a `label_encoding`. The ids
/// come from the dataset, the decisions from the remap, so a remap serves every release of a
/// dataset whose ids move, and a class the remap does not decide is an error naming it (never a
/// silent negative).
///
/// Remap file (JSON):
/// ```
/// {"name": "goose_traversable", "description": "...", "classes": {"asphalt": 1, "sky": 0, "undefined": 255}}
/// ```
/// vita ships the paper's GOOSE remap as `data/remaps/goose_traversable.json` (installed to
/// `share/vita/remaps/`).
///
/// @code
/// auto table = vita::data::read_class_table_csv("goose/goose_label_mapping.csv", "label_key", "class_name");
/// auto enc = vita::data::remap_classes(table, "data/remaps/goose_traversable.json");
/// @endcode

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <vita/core/error.hpp>
#include <vita/data/label_encoding.hpp>

namespace vita::data {

/// One class of a dataset's table.
struct class_name_entry
{
    std::int64_t id;
    std::string name;
};

namespace detail {

/// The comma-separated fields of one CSV line (no quoting: class tables need none).
inline std::vector<std::string> csv_fields(const std::string& line)
{
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ','))
        out.push_back(field);
    if (!line.empty() && line.back() == ',')
        out.emplace_back();
    for (auto& f : out) {
        while (!f.empty() && (f.back() == '\r' || f.back() == ' '))
            f.pop_back();
        while (!f.empty() && f.front() == ' ')
            f.erase(f.begin());
    }
    return out;
}

}  // namespace detail

/// The (id, name) rows of a CSV class table with a header row, from the columns named
/// `id_column` and `name_column`. Throws `argument_error` naming the file (and line) for a missing
/// file or column, a non-integer id, or an empty table.
inline std::vector<class_name_entry> read_class_table_csv(const std::filesystem::path& file, const std::string& id_column,
                                                          const std::string& name_column)
{
    std::ifstream in(file);
    if (!in)
        throw argument_error("cannot open the class table '" + file.string() + "'");
    std::string line;
    if (!std::getline(in, line))
        throw argument_error("the class table '" + file.string() + "' is empty");
    const auto header = detail::csv_fields(line);
    const auto column = [&](const std::string& name) {
        for (std::size_t k = 0; k < header.size(); ++k)
            if (header[k] == name)
                return k;
        throw argument_error("the class table '" + file.string() + "' has no column '" + name + "' (header: " + line + ")");
    };
    const std::size_t id_at = column(id_column), name_at = column(name_column);
    std::vector<class_name_entry> out;
    for (int row = 2; std::getline(in, line); ++row) {
        if (line.find_first_not_of(" \r") == std::string::npos)
            continue;
        const auto f = detail::csv_fields(line);
        const std::string where = "the class table '" + file.string() + "' line " + std::to_string(row);
        if (f.size() <= std::max(id_at, name_at))
            throw argument_error(where + " has " + std::to_string(f.size()) + " fields: '" + line + "'");
        try {
            std::size_t used = 0;
            const std::int64_t id = std::stoll(f[id_at], &used);
            if (used != f[id_at].size())
                throw std::invalid_argument(f[id_at]);
            out.push_back({id, f[name_at]});
        } catch (const std::logic_error&) {
            throw argument_error(where + " has the id '" + f[id_at] + "', which is not an integer");
        }
    }
    if (out.empty())
        throw argument_error("the class table '" + file.string() + "' has no rows");
    return out;
}

/// The class name → value map of a remap file (see the file comment), and its name.
struct class_remap
{
    std::string name;
    std::map<std::string, std::uint8_t> values;
};

/// Reads a remap file. Throws `argument_error` naming the file for invalid JSON, a missing
/// `"classes"` object or a value other than 0, 1, 255.
inline class_remap read_class_remap(const std::filesystem::path& file)
{
    std::ifstream in(file);
    if (!in)
        throw argument_error("cannot open the class remap '" + file.string() + "'");
    class_remap out;
    try {
        nlohmann::json j;
        in >> j;
        out.name = j.value("name", file.stem().string());
        for (const auto& [name, value] : j.at("classes").items()) {
            // a float (0.5, 1e75) is refused, not converted (1e75 to an integer is undefined behaviour)
            const auto v = value.is_number_integer() ? value.get<std::int64_t>() : -1;
            if (v != 0 && v != 1 && v != 255)
                throw argument_error("the class remap '" + file.string() + "' gives class '" + name + "' the value " +
                                     (value.is_number_integer() ? std::to_string(v) : value.dump()) + "; expected 0, 1 or 255");
            out.values[name] = static_cast<std::uint8_t>(v);
        }
    } catch (const nlohmann::json::exception& e) {
        throw argument_error("the class remap '" + file.string() + "' must read {\"classes\": {\"<name>\": 0|1|255}}: " + e.what());
    }
    return out;
}

/// The encoding of a dataset's class `table` by `remap`: each class takes the value of its name.
/// A class whose name the remap does not list is an `argument_error` naming it and `where` (the
/// remap file), unless `unmapped` gives a value for such classes; ids outside the table are an
/// error when labels are encoded (or `unmapped`).
inline label_encoding remap_classes(const std::vector<class_name_entry>& table, const class_remap& remap, const std::string& where,
                                    std::optional<std::uint8_t> unmapped = std::nullopt)
{
    std::vector<label_encoding::entry> entries;
    for (const auto& c : table) {
        const auto it = remap.values.find(c.name);
        if (it == remap.values.end() && !unmapped)
            throw argument_error("the class remap '" + where + "' does not decide the class '" + c.name + "' (id " +
                                 std::to_string(c.id) + ") of the dataset's class table; add it with 0, 1 or 255");
        entries.push_back({c.id, c.name, it == remap.values.end() ? *unmapped : it->second});
    }
    return label_encoding::class_map(std::move(entries), unmapped, "the class remap '" + remap.name + "'");
}

/// `remap_classes` of a remap file.
inline label_encoding remap_classes(const std::vector<class_name_entry>& table, const std::filesystem::path& remap_file,
                                    std::optional<std::uint8_t> unmapped = std::nullopt)
{
    return remap_classes(table, read_class_remap(remap_file), remap_file.string(), unmapped);
}

}  // namespace vita::data
