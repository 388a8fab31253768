// CPUs and memory as a container sees them, from cgroup files laid out in a temporary folder.
#include "server/ContainerLimits.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// bench/fence-race: with rasteriser threads Mesa 22.3's llvmpipe corrupts the heap about once in a
// million frames under load (the workers' SIGSEGVs of the soaks); with LP_NUM_THREADS=0, never.
TEST(ContainerLimitsTest, WorkersRasteriseOnTheirOwnThreadByDefaultSoMesasFenceRaceCannotCorruptThem) {
    for (int cpus : {1, 2, 3, 16}) {
        WorkerShape shape = workerShape(cpus, 0, 0);
        EXPECT_EQ(shape.lpNumThreads, 0) << cpus << " CPUs";
        EXPECT_EQ(shape.workers, std::max(2, cpus)) << cpus << " CPUs: a worker per CPU, at least 2";
    }
    WorkerShape given = workerShape(16, 3, 0);
    EXPECT_EQ(given.workers, 3);
    EXPECT_EQ(given.lpNumThreads, 0);
}

TEST(ContainerLimitsTest, AskedForRasteriserThreadsShareTheCpusWithTheWorkers) {
    WorkerShape shape = workerShape(16, 0, 4);
    EXPECT_EQ(shape.lpNumThreads, 4);
    EXPECT_EQ(shape.workers, 4);
    EXPECT_EQ(workerShape(2, 0, 4).workers, 2) << "at least 2, so one crash never leaves the service without a worker";
    EXPECT_EQ(workerShape(16, 5, 2).workers, 5);
}
