// SPDX-License-Identifier: MIT
// bridge_app (white box): the VMC bundles of one frame as liblo serialises them: under 1200 B
// each, Apply once and last, every name of the set, read back by liblo's own parser.
#include <gtest/gtest.h>
#include <lo/lo.h>

#include <cstring>
#include <string>
#include <vector>

#include "fap/avatar/vmc_mapping.hpp"
#include "vmc_sender.hpp"

namespace {

using fap::avatar::NameSet;

// The messages of a serialised bundle, in order, through liblo's message parser.
std::vector<std::pair<std::string, std::string>> messages(std::vector<std::uint8_t> bundle) {
    std::vector<std::pair<std::string, std::string>> out;
    EXPECT_EQ(std::memcmp(bundle.data(), "#bundle", 8), 0);
    std::size_t at = 16;
    while (at + 4 <= bundle.size()) {
        const std::size_t n = (std::size_t{bundle[at]} << 24) |
                              (std::size_t{bundle[at + 1]} << 16) |
                              (std::size_t{bundle[at + 2]} << 8) | bundle[at + 3];
        at += 4;
        int result = 0;
        lo_message m = lo_message_deserialise(bundle.data() + at, n, &result);
        EXPECT_NE(m, nullptr) << result;
        if (!m) {
            break;
        }
        const char* path = reinterpret_cast<const char*>(bundle.data() + at);
        std::string name;
        if (std::string(lo_message_get_types(m)).starts_with("s")) {
            name = &lo_message_get_argv(m)[0]->s;
        }
        out.emplace_back(path, name);
        lo_message_free(m);
        at += n;
    }
    return out;
}

TEST(VmcBundles, a_frame_is_split_under_1200_bytes_with_apply_once_and_last) {
    fap::FapFrame f;
    f.set(3, 500);
    f.set(23, 1000);
    for (const auto set : {NameSet::Vrm0, NameSet::Vrm1, NameSet::Arkit}) {
        const auto b = bridge::detail::vmc_bundles(f, set, true, 1.5, 1'700'000'000'000'000'000);
        std::vector<std::pair<std::string, std::string>> all;
        std::size_t bytes = 0;
        for (std::size_t i = 0; i < b.count(); ++i) {
            const auto s = b.serialised(i);
            EXPECT_LE(s.size(), bridge::detail::kMaxBundleBytes);
            bytes += s.size();
            const auto m = messages(s);
            all.insert(all.end(), m.begin(), m.end());
        }
        EXPECT_EQ(bytes, b.bytes());
        ASSERT_FALSE(all.empty());
        EXPECT_EQ(all.front().first, "/VMC/Ext/OK");
        EXPECT_EQ(all[1].first, "/VMC/Ext/T");
        EXPECT_EQ(all[2], (std::pair<std::string, std::string>{"/VMC/Ext/Bone/Pos", "Head"}));
        EXPECT_EQ(all[3].second, "LeftEye");
        EXPECT_EQ(all.back().first, "/VMC/Ext/Blend/Apply");
        int applies = 0;
        std::vector<std::string> names;
        for (const auto& [path, name] : all) {
            applies += path == "/VMC/Ext/Blend/Apply";
            if (path == "/VMC/Ext/Blend/Val") {
                names.push_back(name);
            }
        }
        EXPECT_EQ(applies, 1);
        const auto expected = fap::avatar::names(set);
        EXPECT_EQ(names, std::vector<std::string>(expected.begin(), expected.end()));
        // The reference sizes: the 52 perfect-sync values do not fit one datagram.
        EXPECT_EQ(b.count(), set == NameSet::Arkit ? 3u : 1u) << fap::avatar::to_string(set);
    }
}

}  // namespace
