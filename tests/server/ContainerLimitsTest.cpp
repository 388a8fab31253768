// CPUs and memory as a container sees them, from cgroup files laid out in a temporary folder.
#include "server/ContainerLimits.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

using namespace trompe;
namespace fs = std::filesystem;

namespace {

class CgroupTree {
public:
    CgroupTree() : root_(fs::temp_directory_path() / ("trompe-cgroup-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++))) {
        fs::create_directories(root_);
    }
    ~CgroupTree() { fs::remove_all(root_); }
    void write(const std::string& file, const std::string& text) {
        fs::create_directories((root_ / file).parent_path());
        std::ofstream(root_ / file) << text;
    }
    std::string root() const { return root_.string(); }

private:
    static inline int counter_ = 0;
    fs::path root_;
};

} // namespace

TEST(ContainerLimitsTest, CgroupV2QuotaRoundsUpAndAffinityCaps) {
    CgroupTree t;
    t.write("kubepods/pod1/cpu.max", "150000 100000\n"); // 1.5 CPUs
    CpuLimit c = cpuLimit("0::/kubepods/pod1\n", t.root(), 64);
    EXPECT_EQ(c.cpus, 2) << c.source;
    EXPECT_DOUBLE_EQ(c.quota, 1.5);
    EXPECT_EQ(cpuLimit("0::/kubepods/pod1\n", t.root(), 1).cpus, 1) << "the affinity mask is smaller";
    t.write("kubepods/pod1/cpu.max", "max 100000\n");
    EXPECT_EQ(cpuLimit("0::/kubepods/pod1\n", t.root(), 64).cpus, 64) << "no quota: the affinity mask";
}

TEST(ContainerLimitsTest, AnAncestorsQuotaAppliesAndTheSmallestWins) {
    CgroupTree t;
    t.write("kubepods/cpu.max", "200000 100000\n");
    t.write("kubepods/pod1/cpu.max", "max 100000\n");
    t.write("kubepods/pod1/c/cpu.max", "400000 100000\n");
    EXPECT_EQ(cpuLimit("0::/kubepods/pod1/c\n", t.root(), 16).cpus, 2);
}

TEST(ContainerLimitsTest, CgroupV1QuotaAndMemory) {
    CgroupTree t;
    t.write("cpu,cpuacct/docker/x/cpu.cfs_quota_us", "300000\n");
    t.write("cpu,cpuacct/docker/x/cpu.cfs_period_us", "100000\n");
    t.write("memory/docker/x/memory.limit_in_bytes", "2147483648\n");
    const std::string groups = "12:memory:/docker/x\n4:cpu,cpuacct:/docker/x\n1:name=systemd:/docker/x\n";
    EXPECT_EQ(cpuLimit(groups, t.root(), 8).cpus, 3);
    MemoryLimit m = memoryLimit(groups, t.root(), size_t(64) << 30);
    EXPECT_EQ(m.bytes, size_t(2) << 30);
    EXPECT_EQ(m.source, "its cgroup's limit");
    t.write("cpu,cpuacct/docker/x/cpu.cfs_quota_us", "-1\n");
    EXPECT_EQ(cpuLimit(groups, t.root(), 8).cpus, 8) << "-1: no quota";
}

TEST(ContainerLimitsTest, MemoryMaxBelowThePhysicalMemoryOnly) {
    CgroupTree t;
    t.write("a/memory.max", "max\n");
    EXPECT_EQ(memoryLimit("0::/a\n", t.root(), 1000).bytes, 1000u);
    EXPECT_EQ(memoryLimit("0::/a\n", t.root(), 1000).source, "the machine's memory");
    t.write("a/memory.max", "536870912\n");
    EXPECT_EQ(memoryLimit("0::/a\n", t.root(), size_t(8) << 30).bytes, size_t(512) << 20);
    EXPECT_EQ(memoryLimit("garbage\n", t.root(), 1000).bytes, 1000u) << "an unreadable cgroup file changes nothing";
}
