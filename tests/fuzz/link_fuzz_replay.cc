// Runs the link fuzz target without libFuzzer: every file of the seed
// corpus, then random inputs built from valid frames, their mutations and
// noise. The entry point aborts on any violation, failing the test.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "stemcut/controller/link.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> Frame(uint8_t type, const std::vector<uint8_t>& body, uint8_t seq) {
  stemcut::controller::Message m;
  m.type = type;
  m.seq = seq;
  m.length =
      body.size() < stemcut::controller::kMaxBody ? body.size() : stemcut::controller::kMaxBody;
  for (size_t i = 0; i < m.length; ++i) m.body[i] = body[i];
  std::vector<uint8_t> frame(stemcut::controller::kMaxFrame);
  frame.resize(stemcut::controller::EncodeFrame(m, frame.data()));
  return frame;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: link_fuzz_replay CORPUS_DIR RANDOM_INPUTS\n");
    return 2;
  }
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(argv[1])) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    ++files;
  }
  std::mt19937_64 rng(7);
  const long inputs = std::strtol(argv[2], nullptr, 10);
  for (long n = 0; n < inputs; ++n) {
    std::vector<uint8_t> input;
    const int frames = static_cast<int>(rng() % 6);
    for (int f = 0; f < frames; ++f) {
      std::vector<uint8_t> body(rng() % 90);
      for (uint8_t& b : body) b = static_cast<uint8_t>(rng());
      std::vector<uint8_t> frame =
          Frame(static_cast<uint8_t>(1 + rng() % 10), body, static_cast<uint8_t>(rng()));
      if (rng() % 3 == 0 && !frame.empty())
        frame[rng() % frame.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
      input.insert(input.end(), frame.begin(), frame.end());
      if (rng() % 4 == 0) input.push_back(static_cast<uint8_t>(rng()));  // line noise
    }
    LLVMFuzzerTestOneInput(input.data(), input.size());
  }
  std::printf("link fuzz replay: %zu corpus files and %ld random inputs, no violation\n", files,
              inputs);
  return 0;
}
