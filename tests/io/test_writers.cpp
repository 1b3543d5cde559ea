// Durable atomic writes (io/writers.hpp): replace, leave no temporary, fail loudly.
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>
#include <sstream>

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
    EXPECT_FALSE(fs::exists(f.string() + ".tmp"));
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, AnUnwritableDirectoryIsAnErrorNamingThePath) {
    const std::string path = "/nonexistent-vibrobed-dir/x.txt";
    try {
        write_file_atomic(path, "x");
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-vibrobed-dir/x.txt.tmp"), std::string::npos)
            << e.what();
    }
}
