#pragma once
// Hand-made PNG files for the tests of the image readers: a valid signature and IHDR chunk that
// declare any size, followed by whatever image data the test wants (corrupt or missing).
#include <cstdint>
#include <string>

namespace vita::test {

/// CRC-32 of the PNG chunks (ISO 3309, as zlib's crc32).
inline std::uint32_t png_crc(const std::string& bytes)
{
    std::uint32_t c = 0xffffffffu;
    for (const unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k)
            c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
}

inline std::string png_chunk(const std::string& type, const std::string& data)
{
    const auto be32 = [](std::uint32_t v) {
        return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                           static_cast<char>(v)};
    };
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(png_crc(type + data));
}

/// A PNG whose header declares `width` × `height` pixels of `bits` per sample and PNG colour type
/// `colour` (0 grey, 2 RGB, 6 RGBA), with `idat` as its (compressed) image data.
inline std::string png_declaring(std::uint32_t width, std::uint32_t height, std::uint8_t bits, std::uint8_t colour,
                                 const std::string& idat)
{
    std::string ihdr;
    for (const std::uint32_t v : {width, height})
        for (int shift = 24; shift >= 0; shift -= 8)
            ihdr.push_back(static_cast<char>(v >> shift));
    ihdr += std::string{static_cast<char>(bits), static_cast<char>(colour), 0, 0, 0};
    return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("IDAT", idat) + png_chunk("IEND", "");
}

}  // namespace vita::test
