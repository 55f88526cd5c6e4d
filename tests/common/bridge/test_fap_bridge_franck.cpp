// SPDX-License-Identifier: MIT
// fap_bridge's round trip on a tracked face: tracker_node tracks franck.webm (the first 500
// frames), the bridge sends its FAPs as VMC to oscdump, oscsendfile replays the recording into
// the bridge's --from-vmc, and what the names carry comes back.
#include "bridge_test_util.hpp"

namespace {

using namespace fap::testing::bridge;

TEST(BridgeFranck, a_tracked_face_comes_back_through_vmc) {
    if (!have("oscdump") || !have("oscsendfile")) {
        GTEST_SKIP() << "no oscdump / oscsendfile (Debian liblo-tools)";
    }
    const fs::path video = fs::path(FAP_SHARED_DATA) / "video" / "franck.webm";
    if (!fs::exists(video)) {
        GTEST_SKIP() << "no " << video;
    }
    fap::testing::TempFolder tmp;
    const fs::path tracked = tmp.path() / "franck.fap";
    const auto t = fap::testing::run_command(
            std::string(TRACKER_NODE_PATH) + " --input " + video.string() +
            " --auto-init --max-frames 500 --fap-out " + tracked.string() + " --log-level warn");
    ASSERT_EQ(t.status, 0) << t.output;
    for (const auto set : {NameSet::Arkit, NameSet::Vrm0}) {
        const auto rs = round_trip(tmp.path(), tracked, set, "8");
        EXPECT_GE(rs.size(), 10u) << fap::avatar::to_string(set);
        for (const auto& [fap, r] : rs) {
            EXPECT_GE(r, 0.9) << fap::avatar::to_string(set) << " FAP " << fap;
            std::printf("%s FAP %d r %.3f\n", std::string(fap::avatar::to_string(set)).c_str(), fap,
                        r);
        }
    }
}

}  // namespace
