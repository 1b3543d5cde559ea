// Durable atomic writes (io/writers.hpp): replace, leave no temporary, fail loudly.
#include "vibrobed/io/writers.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>
#include <sstream>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace vibrobed;

namespace {
std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
} // namespace

TEST(WriteFileAtomic, ReplacesTheFileAndLeavesNoTemporary) {
    const auto dir = fs::temp_directory_path() / ("vibrobed_write_atomic_" + std::to_string(getpid()));
    fs::remove_all(dir);
    create_directories_durably((dir / "a" / "b").string());
    create_directories_durably((dir / "a" / "b").string()); // idempotent
    ASSERT_TRUE(fs::is_directory(dir / "a" / "b"));
    const auto f = dir / "a" / "b" / "x.txt";
    write_file_atomic(f.string(), "first\n");
    EXPECT_EQ(slurp(f), "first\n");
    const std::string big(1 << 20, 'z');
    write_file_atomic(f.string(), big);
    EXPECT_EQ(slurp(f), big);
    write_file_atomic(f.string(), "");
    EXPECT_EQ(slurp(f), "");
    // Only x.txt is left: no temporary of any name.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "a" / "b"), fs::directory_iterator{}), 1);
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, ManyWritersOfOneFileLeaveOneCompleteVersion) {
    // Two sweeps sharing a directory may write one file at the same moment: each writes a
    // temporary of its own and renames it, so the file is always one writer's whole content.
    const auto dir = fs::temp_directory_path() / ("vibrobed_atomic_many_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto f = (dir / "shared.txt").string();
    std::vector<std::thread> threads;
    std::atomic<int> errors{0};
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            const std::string content(100000 + t, static_cast<char>('a' + t));
            for (int i = 0; i < 50; ++i) {
                try {
                    write_file_atomic(f, content);
                } catch (const std::exception&) {
                    ++errors;
                }
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(errors.load(), 0);
    const std::string got = slurp(f);
    ASSERT_GE(got.size(), 100000u);
    const auto t = static_cast<std::size_t>(got[0] - 'a');
    EXPECT_EQ(got, std::string(100000 + t, got[0]));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, AnUnwritableDirectoryIsAnErrorNamingThePath) {
    const std::string path = "/nonexistent-vibrobed-dir/x.txt";
    try {
        write_file_atomic(path, "x");
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("/nonexistent-vibrobed-dir/x.txt."), std::string::npos) << what;
        EXPECT_NE(what.find(".tmp"), std::string::npos) << what;
    }
}
