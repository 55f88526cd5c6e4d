// SPDX-License-Identifier: MIT
// DDS domains that no other test process on this machine uses at the same time.
//
// ctest runs every test in its own process, several at once. Two tests on one domain see each
// other's readers and writers: a writer's "wait for a reader" returns on the other test's player
// and its samples go to nobody, so a domain picked from the pid (pid % N) fails now and then.
// Here each domain is held by an flock on a file of its own, released by the kernel when the
// process ends (crashed or not), so concurrent tests never share one.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fap::testing {

// Cyclone's ports are 7400 + 250 * domain + ...: domains 1..100 keep them below the
// ephemeral range (32768), where the kernel could hand one to another socket.
inline constexpr std::uint32_t kFirstTestDomain = 1;
inline constexpr std::uint32_t kLastTestDomain = 100;

// Takes a domain no other process holds and keeps it for the rest of this process.
inline std::uint32_t hold_new_domain() {
    const std::filesystem::path dir =
            std::filesystem::temp_directory_path() / "fapcast-dds-domains";
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    std::filesystem::permissions(dir, std::filesystem::perms::all, ec);  // shared by all users
    constexpr std::uint32_t count = kLastTestDomain - kFirstTestDomain + 1;
    const auto start = static_cast<std::uint32_t>(::getpid()) % count;  // spread the search
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t domain = kFirstTestDomain + (start + i) % count;
        const std::string lock = (dir / ("domain-" + std::to_string(domain) + ".lock")).string();
        const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
        if (fd < 0) {
            continue;
        }
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
            return domain;  // the descriptor stays open: the lock lasts the process
        }
        ::close(fd);
    }
    std::fprintf(stderr, "no free DDS test domain in %u..%u (locks in %s)\n", kFirstTestDomain,
                 kLastTestDomain, dir.c_str());
    std::abort();
}

// This process's own domain: the same on every call.
inline std::uint32_t test_domain() {
    static const std::uint32_t domain = hold_new_domain();
    return domain;
}

inline std::string test_domain_arg() { return std::to_string(test_domain()); }

}  // namespace fap::testing
