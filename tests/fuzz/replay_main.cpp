// SPDX-License-Identifier: MIT
// Runs a libFuzzer target's LLVMFuzzerTestOneInput over files, without libFuzzer: the normal
// (gcc) build replays the kept crashers and the seeds as a ctest. The target checks the contract
// itself (an exception other than the documented one ends the run, a broken round trip traps);
// this driver adds the time bound and fails when it was given no input at all.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// One input may take this long on a loaded 2-core CI machine before it counts as a hang.
constexpr std::chrono::seconds kMaxSecondsPerInput{5};

std::vector<std::filesystem::path> inputs_in(const std::filesystem::path& arg) {
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(arg)) {
        for (const auto& e : std::filesystem::recursive_directory_iterator(arg)) {
            if (e.is_regular_file()) {
                files.push_back(e.path());
            }
        }
    } else if (std::filesystem::is_regular_file(arg)) {
        files.push_back(arg);
    }
    return files;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::filesystem::path> files;
    for (int i = 1; i < argc; ++i) {
        const auto found = inputs_in(argv[i]);
        if (found.empty()) {
            std::cerr << argv[0] << ": error: no input file in '" << argv[i] << "'\n";
            return 2;
        }
        files.insert(files.end(), found.begin(), found.end());
    }
    if (files.empty()) {
        std::cerr << "usage: " << argv[0] << " FILE_OR_DIR...\n";
        return 2;
    }
    int slow = 0;
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
        const auto t0 = std::chrono::steady_clock::now();
        (void)LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                     bytes.size());
        const auto took = std::chrono::steady_clock::now() - t0;
        if (took > kMaxSecondsPerInput) {
            std::cerr << f.string() << ": took " << std::chrono::duration<double>(took).count()
                      << " s (a hang)\n";
            ++slow;
        }
    }
    std::cout << files.size() << " inputs replayed, " << slow << " too slow\n";
    return slow == 0 ? 0 : 1;
}
