// Frame ranges, output patterns and manifests of the batch renderer (job/frames.h,
// job/manifest.h).

#include <gtest/gtest.h>

#include "core/error.h"
#include "job/batch.h"
#include "job/frames.h"
#include "job/manifest.h"
#include "support/test_support.h"

using namespace mdlc;

TEST(Frames, GoodRanges) {
    EXPECT_EQ(job::parseFrames("7"), (std::vector<int>{7}));
    EXPECT_EQ(job::parseFrames("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
    EXPECT_EQ(job::parseFrames("1-9:3"), (std::vector<int>{1, 4, 7}));
    EXPECT_EQ(job::parseFrames("1-240:2").size(), 120u);
    EXPECT_EQ(job::parseFrames("1,5,10-12"), (std::vector<int>{1, 5, 10, 11, 12}));
    EXPECT_EQ(job::parseFrames(" 3 , 0-1 "), (std::vector<int>{3, 0, 1}));  // order as given
    EXPECT_EQ(job::parseFrames("4-4"), (std::vector<int>{4}));
    EXPECT_EQ(job::formatFrames({1, 2, 3, 5, 7, 8}), "1-3,5,7-8");
}

TEST(Frames, BadRangesAreClearErrors) {
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("5-1"); }), "before the start");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1-"); }), "missing end");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("a-b"); }), "'a' is not a frame");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1-10:0"); }), "at least 1");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1-10:x"); }), "step");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1-10,5-12"); }),
                    "frame 5 appears twice");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("3,3"); }), "appears twice");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames(""); }), "empty");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1,,2"); }), "empty item");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("-3"); }), "missing start");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1.5"); }), "not a frame");
    for (const char* bad : {"5-1", "1-", "a-b", "1-10:0", "1-3,2"})
        EXPECT_CONTAINS(test::errorMessage([&] { job::parseFrames(bad); }), "--frames");
    // At most a million frames in one --frames (the fuzzer's '4-1111111' took over 10 s).
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("4-1111111"); }),
                    "more than 1000000 frames");
    EXPECT_CONTAINS(test::errorMessage([] { job::parseFrames("1-600000,700000-1300000"); }),
                    "more than 1000000 frames");
    EXPECT_EQ(job::parseFrames("0-1999998:2").size(), 1000000u);
}

TEST(Frames, PatternsPadLikeBlender) {
    EXPECT_EQ(job::expandPattern("out/shot.####.exr", 7), "out/shot.0007.exr");
    EXPECT_EQ(job::expandPattern("out/shot.##.exr", 12345), "out/shot.12345.exr");  // wider
    EXPECT_EQ(job::expandPattern("out/shot.#.exr", 3), "out/shot.3.exr");
    EXPECT_EQ(job::expandPattern("out/shot.%04d.exr", 42), "out/shot.0042.exr");
    EXPECT_EQ(job::expandPattern("out/shot.%d.exr", 42), "out/shot.42.exr");
    EXPECT_EQ(job::expandPattern("out/shot.%02d.exr", 123), "out/shot.123.exr");
    EXPECT_EQ(job::expandPattern("f###/x_##.exr", 5), "f005/x_05.exr");
    EXPECT_EQ(job::expandPattern("still.exr", 5), "still.exr");
    EXPECT_EQ(job::expandPattern("100%.exr", 5), "100%.exr");
    EXPECT_TRUE(job::hasFrameField("a.####.exr"));
    EXPECT_TRUE(job::hasFrameField("a.%04d.exr"));
    EXPECT_FALSE(job::hasFrameField("a.exr"));
    EXPECT_FALSE(job::hasFrameField("100%.exr"));
}

TEST(Frames, Chunks) {
    auto c = job::chunkFrames(job::parseFrames("1-25"), 10);
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[2], (std::vector<int>{21, 22, 23, 24, 25}));
    EXPECT_CONTAINS(test::errorMessage([] { job::chunkFrames({1}, 0); }), "--chunk");
}

TEST(Frames, PerFrameSeeds) {
    EXPECT_NE(job::frameSeed(1, 1, false), job::frameSeed(1, 2, false));
    EXPECT_NE(job::frameSeed(1, 1, false), job::frameSeed(2, 1, false));
    EXPECT_EQ(job::frameSeed(9, 1, true), 9u);
    EXPECT_EQ(job::frameSeed(9, 2, true), 9u);
}

TEST(Manifest, DefaultPathAndMerge) {
    EXPECT_EQ(job::defaultManifestPath("out/shot.####.exr"), "out/shot.manifest.json");
    EXPECT_EQ(job::defaultManifestPath("out/shot_%04d.exr"), "out/shot.manifest.json");
    EXPECT_EQ(job::defaultManifestPath("####.exr"), "frames.manifest.json");

    auto record = [](int frame, const char* status, const char* message = "") {
        job::FrameRecord r;
        r.frame = frame;
        r.status = status;
        r.message = message;
        return r;
    };
    job::Manifest a, b;
    for (int f : {1, 2}) a.records.push_back(record(f, "done"));
    a.records.push_back(record(3, "failed", "boom"));
    b.records.push_back(record(3, "pending"));
    b.records.push_back(record(4, "failed", "disk full"));
    job::Manifest m = job::mergeManifests({a, b}, job::parseFrames("1-5"), "s.####.exr");
    ASSERT_EQ(m.records.size(), 5u);
    EXPECT_EQ(m.records[2].status, "failed");
    EXPECT_EQ(m.records[2].message, "boom");
    EXPECT_EQ(m.records[4].status, "pending");
    EXPECT_EQ(m.records[4].output, "s.0005.exr");
    const auto s = m.summary();
    EXPECT_EQ(s.done, 2);
    EXPECT_EQ(s.failed, 2);
    EXPECT_EQ(s.pending, 1);

    test::TempDir dir;
    m.write(dir.file("m.json"));
    job::Manifest back = job::Manifest::read(dir.file("m.json"));
    EXPECT_EQ(back.records.size(), 5u);
    EXPECT_EQ(back.records[3].message, "disk full");
}
