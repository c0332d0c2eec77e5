#pragma once
// Tiny dataset trees for the tests of vita/data: fresh temporary folders, PNG and .npy writers,
// a rendered mini `vita synth` dataset, and comparisons of cv::Mat bytes.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vita/io/npy.hpp>
#include <vita/synth/dataset.hpp>

namespace vita::test {

namespace fs = std::filesystem;

/// An empty folder under the system's temporary folder.
inline fs::path fresh_dir(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / ("vita_test_data_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

/// Writes `m` (any OpenCV-writable Mat) to `file`, creating its folder.
inline void write_png(const fs::path& file, const ::cv::Mat& m)
{
    fs::create_directories(file.parent_path());
    if (!::cv::imwrite(file.string(), m))
        throw std::runtime_error("test fixture: cannot write " + file.string());
}

/// Writes a CV_32FC1 Mat as a float32 .npy.
inline void write_npy(const fs::path& file, const ::cv::Mat& m)
{
    fs::create_directories(file.parent_path());
    const ::cv::Mat c = m.clone();
    vita::io::write_npy(file.string(), c.ptr<float>(0), {c.rows, c.cols});
}

inline void write_text(const fs::path& file, const std::string& text)
{
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
}

/// A (rows, cols) 1-channel 8-bit Mat whose value is f(r, c).
template <class F>
::cv::Mat gray(int rows, int cols, F f)
{
    ::cv::Mat m(rows, cols, CV_8UC1);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(f(r, c));
    return m;
}

/// A (rows, cols) BGR image with a distinct colour per pixel.
inline ::cv::Mat colourful(int rows, int cols, int seed = 0)
{
    ::cv::Mat m(rows, cols, CV_8UC3);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            m.at<::cv::Vec3b>(r, c) = {static_cast<std::uint8_t>(r * 7 + seed), static_cast<std::uint8_t>(c * 11 + seed),
                                       static_cast<std::uint8_t>((r + c) * 5 + 3 * seed)};
    return m;
}

/// Same type, size and bytes (NaN payloads included).
inline bool same_bytes(const ::cv::Mat& a, const ::cv::Mat& b)
{
    if (a.type() != b.type() || a.rows != b.rows || a.cols != b.cols)
        return false;
    if (a.empty())
        return true;
    const ::cv::Mat ca = a.clone(), cb = b.clone();
    return std::memcmp(ca.data, cb.data, ca.total() * ca.elemSize()) == 0;
}

/// The PNG writer `synth::write_sample` is given (RGB in, stored as an RGB PNG).
struct png_sample_writer
{
    void write_rgb(const std::string& path, int width, int height, const std::uint8_t* rgb) const
    {
        ::cv::Mat m(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb)), bgr;
        ::cv::cvtColor(m, bgr, ::cv::COLOR_RGB2BGR);
        write_png(path, bgr);
    }
    void write_gray(const std::string& path, int width, int height, const std::uint8_t* g) const
    {
        write_png(path, ::cv::Mat(height, width, CV_8UC1, const_cast<std::uint8_t*>(g)));
    }
};

/// A `vita synth` dataset of `scenes` scenes of size × size at `root`, with the manifest's
/// "scenes" list that the reader takes the split order from. Returns the samples by split.
inline std::vector<std::pair<std::string, std::vector<synth::sample>>> render_synth(const fs::path& root, std::size_t scenes,
                                                                                    int size)
{
    synth::dataset_options o;
    o.scenes = scenes;
    o.size = size;
    o.seed = 5;
    nlohmann::json manifest{{"generator", "vita synth"}, {"scenes", nlohmann::json::array()}};
    std::vector<std::pair<std::string, std::vector<synth::sample>>> out;
    for (const auto& plan : synth::plan_splits(o)) {
        const std::string dir = (root / plan.name).string();
        synth::make_split_folders(dir, o.annotators);
        out.push_back({plan.name, {}});
        for (const auto& t : plan.scenes) {
            out.back().second.push_back(synth::make_sample(o, t));
            synth::write_sample(out.back().second.back(), dir, o.annotators, png_sample_writer{});
            manifest["scenes"].push_back({{"id", t.id()}, {"split", t.split}});
        }
    }
    write_text(root / "manifest.json", manifest.dump(2));
    return out;
}

}  // namespace vita::test
