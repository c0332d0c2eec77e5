#pragma once
/// @file
/// How raw label pixels become the {0, 1, 255} of `sample::label`. The encoding is always
/// explicit: a 0/255 PNG read as 0/1 would silently turn every positive pixel into "ignore", so
/// no reader guesses it.
///
/// - `binary_0_1()`: {0 → 0, 1 → 1, 255 → 255}
/// - `binary_0_255()`: {0 → 0, 255 → 1} (the 0/255 PNGs that `vita synth` writes)
/// - `class_map(...)`: class id → 0/1/255, from a table or a JSON file; ids the map does not
///   list are an error, or take a declared default value.
///
/// Raw labels are 1-channel 8- or 16-bit images (class ids up to 65535). `apply` throws a
/// `vita::argument_error` naming the file, the first offending value and its pixel.
///
/// @code
/// auto enc = vita::data::label_encoding::class_map_file("classes.json");   // synth class table
/// cv::Mat label = enc.apply(cv::imread(path, cv::IMREAD_UNCHANGED), path);
/// @endcode

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <vita/core/error.hpp>
#include <vita/data/sample.hpp>

namespace vita::data {

/// A raw label value → {0, 1, 255} table.
class label_encoding
{
public:
    /// One mapped class: raw id, name (may be empty) and value (0, 1 or 255).
    struct entry
    {
        std::int64_t id;
        std::string name;
        std::uint8_t value;
    };

    /// {0 → 0, 1 → 1, 255 → 255}.
    static label_encoding binary_0_1()
    {
        return label_encoding("binary 0/1", {{0, "", 0}, {1, "", 1}, {255, "", label_value::ignore}}, std::nullopt);
    }

    /// {0 → 0, 255 → 1}.
    static label_encoding binary_0_255() { return label_encoding("binary 0/255", {{0, "", 0}, {255, "", 1}}, std::nullopt); }

    /// Class ids → value. `unmapped`: the value of ids not listed (0, 1 or 255), or none (default):
    /// such an id is an error. Throws `argument_error` for ids outside [0, 65535], repeated ids
    /// and values other than 0, 1, 255.
    static label_encoding class_map(std::vector<entry> entries, std::optional<std::uint8_t> unmapped = std::nullopt,
                                    std::string name = "class map")
    {
        return label_encoding(std::move(name), std::move(entries), unmapped);
    }

    /// `class_map` of an id → value map.
    static label_encoding class_map(const std::map<std::int64_t, std::uint8_t>& map,
                                    std::optional<std::uint8_t> unmapped = std::nullopt)
    {
        std::vector<entry> entries;
        for (const auto& [id, value] : map)
            entries.push_back({id, "", value});
        return class_map(std::move(entries), unmapped);
    }

    /// `class_map` from a JSON file, either
    /// - an object of id → value, `{"0": 0, "3": 1, "13": 255}`, or
    /// - the class table that `vita synth` writes (`classes.json`): `"classes"` (objects with
    ///   `"id"` and `"name"`) and `"traversable"` (the positive ids); every listed class that is not
    ///   traversable maps to 0.
    /// Throws `vita::argument_error` naming the file for anything else.
    static label_encoding class_map_file(const std::filesystem::path& file, std::optional<std::uint8_t> unmapped = std::nullopt)
    {
        std::ifstream in(file);
        if (!in)
            throw argument_error("cannot open class map '" + file.string() + "'");
        const std::string where = "class map '" + file.string() + "'";
        nlohmann::json j;
        try {
            in >> j;
        } catch (const nlohmann::json::exception& e) {
            throw argument_error(where + " is not valid JSON: " + e.what());
        }
        std::vector<entry> entries;
        // Ids and values are JSON integers; a float (0.5, 1e75) is refused, not converted (1e75 to an
        // integer is undefined behaviour).
        const auto integer = [&](const nlohmann::json& v) {
            if (!v.is_number_integer())
                throw argument_error(where + " holds " + v.dump() + " where an integer is expected");
            return v.get<std::int64_t>();
        };
        try {
            if (j.is_object() && j.contains("traversable")) {
                std::vector<std::int64_t> positive;
                if (!j.at("traversable").is_array())
                    throw argument_error(where + ": 'traversable' must be a list of class ids");
                for (const auto& id : j.at("traversable"))
                    positive.push_back(integer(id));
                const auto is_positive = [&](std::int64_t id) {
                    return std::find(positive.begin(), positive.end(), id) != positive.end();
                };
                if (j.contains("classes"))
                    for (const auto& c : j.at("classes"))
                        entries.push_back({integer(c.at("id")), c.value("name", std::string()),
                                           static_cast<std::uint8_t>(is_positive(integer(c.at("id"))))});
                for (std::int64_t id : positive)
                    if (std::none_of(entries.begin(), entries.end(), [&](const entry& e) { return e.id == id; }))
                        entries.push_back({id, "", 1});
            } else if (j.is_object()) {
                for (const auto& [key, value] : j.items()) {
                    std::size_t used = 0;
                    const std::int64_t id = std::stoll(key, &used);
                    if (used != key.size())
                        throw std::invalid_argument(key);
                    entries.push_back({id, "", checked_value(integer(value), where + " at id " + key)});
                }
            } else {
                throw argument_error(where + " must be a JSON object");
            }
        } catch (const nlohmann::json::exception& e) {
            throw argument_error(where + " must read {\"<id>\": 0|1|255, ...} or {\"classes\": [...], \"traversable\": [ids]}: " +
                                 e.what());
        } catch (const argument_error&) {
            throw;  // already says what is wrong
        } catch (const std::logic_error& e) {  // std::stoll
            throw argument_error(where + " has a key that is not an integer class id: '" + std::string(e.what()) + "'");
        }
        return label_encoding(where, std::move(entries), unmapped);
    }

    /// The {0, 1, 255} label (CV_8UC1) of a raw 1-channel 8- or 16-bit label image read from
    /// `file` (named in errors).
    ::cv::Mat apply(const ::cv::Mat& raw, const std::string& file) const
    {
        if (raw.empty())
            throw argument_error("label '" + file + "' is empty");
        if (raw.channels() != 1 || (raw.depth() != CV_8U && raw.depth() != CV_16U))
            throw argument_error("label '" + file + "' has " + std::to_string(raw.channels()) +
                                 " channels of depth " + std::to_string(raw.depth()) +
                                 "; expected a 1-channel 8- or 16-bit image of label values");
        ::cv::Mat out(raw.rows, raw.cols, CV_8UC1);
        const bool wide = raw.depth() == CV_16U;
        for (int r = 0; r < raw.rows; ++r) {
            std::uint8_t* dst = out.ptr<std::uint8_t>(r);
            for (int c = 0; c < raw.cols; ++c) {
                const int v = wide ? raw.at<std::uint16_t>(r, c) : raw.at<std::uint8_t>(r, c);
                const std::int16_t m = (*lut_)[static_cast<std::size_t>(v)];
                if (m < 0)
                    throw argument_error("label '" + file + "' has value " + std::to_string(v) + " at (row " +
                                         std::to_string(r) + ", column " + std::to_string(c) + "), which " + name_ +
                                         " does not map (it maps " + mapped_ids() + ")");
                dst[c] = static_cast<std::uint8_t>(m);
            }
        }
        return out;
    }

    /// The value of raw id `id`, or none when it is not mapped.
    std::optional<std::uint8_t> value_of(std::int64_t id) const
    {
        if (id < 0 || id > 65535 || (*lut_)[static_cast<std::size_t>(id)] < 0)
            return std::nullopt;
        return static_cast<std::uint8_t>((*lut_)[static_cast<std::size_t>(id)]);
    }

    const std::string& name() const { return name_; }
    /// The listed classes, in the order given.
    const std::vector<entry>& entries() const { return entries_; }
    /// The value of ids that are not listed, or none (an error).
    std::optional<std::uint8_t> unmapped() const { return unmapped_; }

private:
    using table = std::array<std::int16_t, 65536>;  ///< raw value → 0/1/255, or -1 for unmapped

    label_encoding(std::string name, std::vector<entry> entries, std::optional<std::uint8_t> unmapped)
        : name_(std::move(name)), entries_(std::move(entries)), unmapped_(unmapped)
    {
        auto t = std::make_shared<table>();
        const std::int16_t fill = unmapped ? checked_value(*unmapped, name_ + " (value of unmapped ids)") : -1;
        t->fill(fill);
        std::vector<bool> seen(65536, false);
        for (const entry& e : entries_) {
            if (e.id < 0 || e.id > 65535)
                throw argument_error(name_ + " has class id " + std::to_string(e.id) + "; expected ids in [0, 65535]");
            if (seen[static_cast<std::size_t>(e.id)])
                throw argument_error(name_ + " lists class id " + std::to_string(e.id) + " twice");
            seen[static_cast<std::size_t>(e.id)] = true;
            (*t)[static_cast<std::size_t>(e.id)] = checked_value(e.value, name_ + " at id " + std::to_string(e.id));
        }
        lut_ = std::move(t);
    }

    static std::uint8_t checked_value(std::int64_t v, const std::string& where)
    {
        if (v != label_value::not_traversable && v != label_value::traversable && v != label_value::ignore)
            throw argument_error(where + " has value " + std::to_string(v) + "; expected 0, 1 or 255");
        return static_cast<std::uint8_t>(v);
    }

    std::string mapped_ids() const
    {
        std::string s;
        for (std::size_t k = 0; k < entries_.size(); ++k) {
            if (k == 8) {
                s += ", ... (" + std::to_string(entries_.size()) + " ids)";
                break;
            }
            s += (k ? ", " : "") + std::to_string(entries_[k].id);
        }
        return s;
    }

    std::string name_;
    std::vector<entry> entries_;
    std::optional<std::uint8_t> unmapped_;
    std::shared_ptr<const table> lut_;
};

}  // namespace vita::data
