#pragma once
// The official state-dict key lists of tests/data/sam2/ (`key rank d0 d1 ...` per line), read into
// key → shape, shared by the SAM2 key tests.
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace vita::test {

using key_shapes = std::map<std::string, std::vector<std::int64_t>>;

/// The keys and shapes of `tests/data/sam2/<file>`; empty when the file cannot be read.
inline key_shapes read_sam2_key_list(const std::string& file)
{
    std::ifstream in(std::string(VITA_TEST_DATA_DIR) + "/sam2/" + file);
    key_shapes out;
    std::string key;
    std::size_t rank = 0;
    while (in >> key >> rank) {
        std::vector<std::int64_t> shape(rank);
        for (auto& s : shape)
            in >> s;
        out[key] = shape;
    }
    return out;
}

}  // namespace vita::test
