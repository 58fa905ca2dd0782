// The grey and alpha bytes GraphicsMagick gives Nav2's current map loader for an image:
// the image converted with type(GrayscaleType) and read back as "I" CharPixel, and the
// original's "A" channel when it has one (matte). Written for tvo's tests from GraphicsMagick's
// documented Magick++ API, to check tvo's emulation of that conversion against the real library.
// Usage: gm_grey IMAGE OUT.raw   (writes width, height, matte as 3 little-endian uint32, then
// width*height grey bytes, then width*height alpha bytes when matte)
#include <Magick++.h>
#include <cstdint>
#include <cstdio>
#include <vector>

int main(int argc, char ** argv)
{
  if (argc != 3) {
    std::fprintf(stderr, "usage: gm_grey IMAGE OUT.raw\n");
    return 2;
  }
  Magick::InitializeMagick(argv[0]);
  try {
    Magick::Image img(argv[1]);
    Magick::Image gray = img;
    gray.type(Magick::GrayscaleType);
    const uint32_t width = gray.columns(), height = gray.rows();
    const uint32_t matte = img.matte() ? 1 : 0;
    std::vector<uint8_t> grey(static_cast<size_t>(width) * height);
    gray.write(0, 0, width, height, "I", Magick::CharPixel, grey.data());
    std::FILE * out = std::fopen(argv[2], "wb");
    if (!out) {
      return 1;
    }
    const uint32_t head[3] = {width, height, matte};
    std::fwrite(head, sizeof(uint32_t), 3, out);
    std::fwrite(grey.data(), 1, grey.size(), out);
    if (matte) {
      std::vector<uint8_t> alpha(grey.size());
      img.write(0, 0, width, height, "A", Magick::CharPixel, alpha.data());
      std::fwrite(alpha.data(), 1, alpha.size(), out);
    }
    std::fclose(out);
  } catch (const std::exception & e) {
    std::fprintf(stderr, "gm_grey: %s\n", e.what());
    return 1;
  }
  return 0;
}
