// Checkpoints: bit-exact round trip, exact continuation (also across a neighbour-list rebuild
// and a wrap of the strain coordinate), refusal of damaged files, atomic replacement with the
// previous checkpoint kept, and the fallback to it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "sphero/core/error.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/io/atomic_file.hpp"
#include "sphero/io/checkpoint.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;

TaskParams small_task() {
  TaskParams p;
  p.N = 64;
  p.alpha = 1;
  p.phi = 0.8;
  p.gdot = 1e-2;
  p.strain = 2;
  p.transient = 0.5;
  p.sample_every = 0.05;
  return p;
}

// ---- files ----

using TempDir = test::TempDirTest;

using test::slurp;
using test::spit;

using test::error_of;

// ---- bit-for-bit comparison ----

using test::expect_bits;
void expect_bits(double a, double b, const std::string& what) {
  EXPECT_EQ(0, std::memcmp(&a, &b, sizeof a)) << what << ": " << a << " vs " << b;
}

void expect_same(const RunState& a, const RunState& b) {
  const Configuration &ca = a.dyn.config, &cb = b.dyn.config;
  expect_bits(ca.box.L, cb.box.L, "box.L");
  expect_bits(ca.box.gamma, cb.box.gamma, "box.gamma");
  expect_bits(ca.x, cb.x, "x");
  expect_bits(ca.y, cb.y, "y");
  expect_bits(ca.ux, cb.ux, "ux");
  expect_bits(ca.uy, cb.uy, "uy");
  expect_bits(ca.theta, cb.theta, "theta");
  expect_bits(ca.R, cb.R, "R");
  expect_bits(ca.A, cb.A, "A");
  expect_bits(a.dyn.strain, b.dyn.strain, "strain");
  EXPECT_EQ(a.dyn.step, b.dyn.step);
  expect_bits(a.dyn.dnx, b.dyn.dnx, "dnx");
  expect_bits(a.dyn.dny, b.dyn.dny, "dny");
  const NeighborList::Reference &ra = a.dyn.list_ref, &rb = b.dyn.list_ref;
  expect_bits(ra.x, rb.x, "list x");
  expect_bits(ra.y, rb.y, "list y");
  expect_bits(ra.ux, rb.ux, "list ux");
  expect_bits(ra.uy, rb.uy, "list uy");
  expect_bits(ra.L, rb.L, "list L");
  expect_bits(ra.gamma, rb.gamma, "list gamma");
  expect_bits(ra.strain, rb.strain, "list strain");
  EXPECT_EQ(ra.builds, rb.builds);
  EXPECT_EQ(a.dyn.order, b.dyn.order);
  ASSERT_EQ(a.measurements.size(), b.measurements.size());
  for (const auto& [k, v] : a.measurements) {
    ASSERT_TRUE(b.measurements.count(k)) << k;
    expect_bits(v, b.measurements.at(k), "measurement " + k);
  }
  EXPECT_EQ(a.relax.steps, b.relax.steps);
  expect_bits(a.relax.min_r_over_d, b.relax.min_r_over_d, "relax min_r_over_d");
  EXPECT_EQ(a.relax.halvings, b.relax.halvings);
  EXPECT_EQ(a.relax.reached, b.relax.reached);
}

void expect_same(const TaskParams& a, const TaskParams& b) {
  const ArrayMap ma = a.to_map(), mb = b.to_map();
  for (const auto& [k, v] : ma) expect_bits(v, mb.at(k), "param " + k);
}

void expect_same_series(const TaskRun& a, const TaskRun& b) {
  const SampleSeries &sa = a.sampler().series(), &sb = b.sampler().series();
  ASSERT_EQ(sa.names(), sb.names());
  ASSERT_EQ(sa.rows(), sb.rows());
  for (const std::string& name : sa.names())
    expect_bits(sa.column(name), sb.column(name), "series " + name);
}

// ---- tests ----

using CheckpointTest = TempDir;

TEST_F(CheckpointTest, RoundTripOfARealStateIsBitExact) {
  const TaskParams p = small_task();
  TaskRun run(p);
  run.advance(3000);  // past the transient (2500 steps): the series has rows
  RunState s = run.state();
  ASSERT_GT(run.sampler().series().rows(), 0u);
  // Values a text format would lose, and measurements of any length.
  s.measurements["extra/empty"] = {};
  s.measurements["extra/special"] = {-0.0, std::numeric_limits<double>::infinity(),
                                     std::numeric_limits<double>::denorm_min(),
                                     std::numeric_limits<double>::quiet_NaN(), 0.1};
  Provenance prov = provenance();
  prov.build_flags = std::string("-O2 with\nnewline and \0 bytes", 28);
  const std::string path = file("run.chk");
  write_checkpoint(path, p, s, prov);
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  const Checkpoint ck = read_checkpoint(path);
  expect_same(p, ck.params);
  expect_same(s, ck.state);
  EXPECT_EQ(ck.provenance.code_version, prov.code_version);
  EXPECT_EQ(ck.provenance.version, prov.version);
  EXPECT_EQ(ck.provenance.compiler, prov.compiler);
  EXPECT_EQ(ck.provenance.build_type, prov.build_type);
  EXPECT_EQ(ck.provenance.build_flags, prov.build_flags);
  EXPECT_EQ(ck.provenance.isa, prov.isa);
}

// Continues `saved` through a checkpoint file for `steps` more steps.
std::unique_ptr<TaskRun> continue_via_file(const std::string& path, const TaskParams& p,
                                           const RunState& saved, long long steps) {
  write_checkpoint(path, p, saved, provenance());
  const Checkpoint ck = read_checkpoint(path);
  auto run = std::make_unique<TaskRun>(ck.params, ck.state);
  EXPECT_EQ(run->advance(steps), steps);
  return run;
}

TEST_F(CheckpointTest, ContinuationIsExact) {
  const TaskParams p = small_task();
  const long long M = 3000;
  TaskRun a(p);
  ASSERT_EQ(a.advance(2 * M), 2 * M);
  TaskRun b(p);
  ASSERT_EQ(b.advance(M), M);
  const auto c = continue_via_file(file("run.chk"), p, b.state(), M);
  expect_same(a.state(), c->state());
  expect_same_series(a, *c);
  ASSERT_GT(a.sampler().series().rows(), 5u);
}

// A list build sorts the particles anew (heun_integrator.hpp): the step taken is one whose build
// changed the order, so the checkpoint before it holds the old order and the one after the new.
TEST_F(CheckpointTest, ContinuationIsExactRightAfterAndBeforeAListRebuildAndReorder) {
  const TaskParams p = small_task();
  TaskRun b(p);
  b.advance(2600);  // into the sampled part
  // Step until a step rebuilds the list and reorders; keep the state from just before that step.
  RunState before = b.state();
  long long builds = b.integrator().list_builds();
  while (b.integrator().list_builds() == builds || b.state().dyn.order == before.dyn.order) {
    before = b.state();
    builds = b.integrator().list_builds();
    ASSERT_EQ(b.advance(1), 1) << "no rebuild with a reorder before the end of the task";
  }
  const RunState after = b.state();
  ASSERT_EQ(after.dyn.list_ref.builds, builds + 1);
  ASSERT_NE(after.dyn.order, before.dyn.order);
  const long long split = after.dyn.step, end = split + 700;

  TaskRun a(p);
  a.advance(end);
  const auto from_after = continue_via_file(file("after.chk"), p, after, end - split);
  expect_same(a.state(), from_after->state());
  expect_same_series(a, *from_after);
  const auto from_before = continue_via_file(file("before.chk"), p, before, end - split + 1);
  expect_same(a.state(), from_before->state());
  expect_same_series(a, *from_before);
}

TEST_F(CheckpointTest, ContinuationIsExactAcrossAStrainWrap) {
  TaskParams p = small_task();
  p.gdot = 0.1;  // gamma gains 0.002 a step and wraps from 1/2 to -1/2 after 250 steps
  p.strain = 3;
  p.transient = 0.2;
  p.sample_every = 0.04;
  TaskRun b(p);
  RunState before = b.state();
  double gamma = b.integrator().configuration().box.gamma;
  while (true) {
    before = b.state();
    ASSERT_EQ(b.advance(1), 1) << "gamma never wrapped";
    const double g = b.integrator().configuration().box.gamma;
    if (g < gamma) break;
    gamma = g;
  }
  const RunState after = b.state();
  ASSERT_LT(after.dyn.config.box.gamma, -0.49);
  const long long split = after.dyn.step, end = split + 400;

  TaskRun a(p);
  a.advance(end);
  ASSERT_LT(a.integrator().strain(), p.strain);
  const auto from_after = continue_via_file(file("after.chk"), p, after, end - split);
  expect_same(a.state(), from_after->state());
  expect_same_series(a, *from_after);
  const auto from_before = continue_via_file(file("before.chk"), p, before, end - split + 1);
  expect_same(a.state(), from_before->state());
  expect_same_series(a, *from_before);
}

// A small real checkpoint for the damage tests.
class DamagedCheckpoint : public TempDir {
 protected:
  void SetUp() override {
    TempDir::SetUp();
    p_ = small_task();
    TaskRun run(p_);
    run.advance(2600);
    state_ = run.state();
    path_ = file("run.chk");
    write_checkpoint(path_, p_, state_, provenance());
    good_ = slurp(path_);
  }
  TaskParams p_;
  RunState state_;
  std::string path_, good_;
};

TEST_F(DamagedCheckpoint, EveryFlippedByteIsRefused) {
  // Each byte of a stride through the file, header, payload and footer alike.
  for (std::size_t k = 0; k < good_.size(); k += 97) {
    std::string bad = good_;
    bad[k] = char(bad[k] ^ 0x10);
    spit(path_, bad);
    const std::string msg = error_of([&] { read_checkpoint(path_); });
    EXPECT_NE(msg, "") << "byte " << k;
    EXPECT_NE(msg.find("checkpoint '" + path_ + "'"), std::string::npos) << msg;
  }
  // A flipped payload byte in particular is a checksum mismatch.
  std::string bad = good_;
  bad[good_.size() / 2] = char(bad[good_.size() / 2] ^ 0x01);
  spit(path_, bad);
  EXPECT_NE(error_of([&] { read_checkpoint(path_); }).find("checksum mismatch"), std::string::npos);
}

TEST_F(DamagedCheckpoint, TruncatedFilesAreRefused) {
  for (std::size_t len : {std::size_t(0), std::size_t(10), std::size_t(24), good_.size() / 2,
                          good_.size() - 24, good_.size() - 1}) {
    spit(path_, good_.substr(0, len));
    const std::string msg = error_of([&] { read_checkpoint(path_); });
    EXPECT_NE(msg.find("checkpoint '" + path_ + "'"), std::string::npos) << len << ": " << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << len << ": " << msg;
  }
  spit(path_, good_ + "x");
  EXPECT_NE(error_of([&] { read_checkpoint(path_); }).find("trailing data"), std::string::npos);
}

TEST_F(DamagedCheckpoint, BadMagicAndVersionAreRefused) {
  spit(path_, "this is a text file, not a checkpoint, long enough for a header\n");
  EXPECT_NE(error_of([&] { read_checkpoint(path_); }).find("bad magic"), std::string::npos);
  std::string v3 = good_;
  v3[8] = 3;
  spit(path_, v3);
  const std::string msg = error_of([&] { read_checkpoint(path_); });
  EXPECT_NE(msg.find("unsupported format version 3"), std::string::npos) << msg;
  EXPECT_NE(error_of([&] { read_checkpoint(file("nope.chk")); }).find("cannot open"),
            std::string::npos);
}

// ---- checksum ----

// Published FNV-1a 64 vectors (test_fnv.c of the FNV reference code, fnv1a_64_vector; the first
// three are also in draft-eastlake-fnv), not values computed here: a wrong offset basis, prime or
// signed byte would still seal and read back consistently, and only these would catch it.
TEST(Fnv1a64, PublishedTestVectors) {
  const struct {
    std::string bytes;
    std::uint64_t hash;
  } vectors[] = {
      {std::string(""), 0xcbf29ce484222325ULL},
      {std::string("a"), 0xaf63dc4c8601ec8cULL},
      {std::string("foobar"), 0x85944171f73967e8ULL},
      {std::string("\0", 1), 0xaf63bd4c8601b7dfULL},        // a zero byte
      {std::string("foobar\0", 7), 0x34531ca7168b8f38ULL},  // trailing zero byte
      {std::string("chongo was here!\n"), 0x46810940eff5f915ULL},
      {std::string("\xff\x00\x00\x01", 4), 0x6961196491cc682dULL},  // bytes >= 0x80 are
      {std::string("\x01\x00\x00\xff", 4), 0xad2bb1774799dfe9ULL},  // unsigned
  };
  for (const auto& v : vectors)
    EXPECT_EQ(fnv1a64(v.bytes.data(), v.bytes.size()), v.hash) << '"' << v.bytes << '"';
}

// The hash of a prefix passed back in continues the hash: what lets a file be hashed piecewise.
TEST(Fnv1a64, ChainingEqualsHashingTheConcatenation) {
  const char raw[] = "chongo was here!\n\xff\x00\x7f";  // with a zero and a high byte
  const std::string s(raw, sizeof raw - 1);
  const std::uint64_t whole = fnv1a64(s.data(), s.size());
  for (std::size_t k = 0; k <= s.size(); ++k) {
    const std::uint64_t head = fnv1a64(s.data(), k);
    EXPECT_EQ(fnv1a64(s.data() + k, s.size() - k, head), whole) << k;
  }
  EXPECT_EQ(fnv1a64("bar", 3, fnv1a64("foo", 3)), 0x85944171f73967e8ULL);  // "foobar"
  EXPECT_EQ(fnv1a64("", 0, 0x1234ULL), 0x1234ULL);                         // no bytes: h unchanged
}

// Rewrites the payload of a checkpoint entry by entry, following the documented layout, and
// seals it with a fresh checksum: damage that the checksum cannot see.
struct RawEntry {
  std::string name;
  std::uint8_t type;
  std::uint64_t count;
  std::string data;
};
std::vector<RawEntry> split_entries(const std::string& file) {
  std::uint64_t payload;
  std::memcpy(&payload, file.data() + 16, 8);
  std::vector<RawEntry> out;
  std::size_t pos = 24;
  const std::size_t end = 24 + payload;
  while (pos < end) {
    RawEntry e;
    std::uint32_t len;
    std::memcpy(&len, file.data() + pos, 4);
    e.name = file.substr(pos + 4, len);
    pos += 4 + len;
    e.type = std::uint8_t(file[pos]);
    std::memcpy(&e.count, file.data() + pos + 1, 8);
    pos += 9;
    const std::size_t bytes = e.type == 3 ? e.count : 8 * e.count;
    e.data = file.substr(pos, bytes);
    pos += bytes;
    out.push_back(e);
  }
  EXPECT_EQ(pos, end);
  return out;
}
std::string seal(const std::vector<RawEntry>& entries,
                 std::uint32_t version = kCheckpointFormatVersion) {
  std::string f = std::string("SPHEROCK") + std::string(16, '\0');
  std::memcpy(&f[8], &version, 4);
  for (const RawEntry& e : entries) {
    const std::uint32_t len = std::uint32_t(e.name.size());
    f.append(reinterpret_cast<const char*>(&len), 4);
    f += e.name;
    f += char(e.type);
    f.append(reinterpret_cast<const char*>(&e.count), 8);
    f += e.data;
  }
  const std::uint64_t payload = f.size() - 24;
  std::memcpy(&f[16], &payload, 8);
  f.append(reinterpret_cast<const char*>(&payload), 8);
  const std::uint64_t h = fnv1a64(f.data(), f.size());
  f.append(reinterpret_cast<const char*>(&h), 8);
  return f + "SPHEROND";
}

TEST_F(DamagedCheckpoint, LayoutIsTheDocumentedOne) {
  const std::vector<RawEntry> entries = split_entries(good_);
  EXPECT_EQ(seal(entries), good_);
  EXPECT_EQ(entries.front().name.substr(0, 7), "params/");
  bool found_x = false;
  for (const RawEntry& e : entries)
    if (e.name == "config/x") {
      found_x = true;
      EXPECT_EQ(e.type, 1);
      ASSERT_EQ(e.count, 64u);
      EXPECT_EQ(0, std::memcmp(e.data.data(), state_.dyn.config.x.data(), 64 * 8));
    }
  EXPECT_TRUE(found_x);
}

// Version 1 had no particle order: its arrays were in the user's labels, which is what the
// identity order says. Version 2 needs the order, and a permutation.
TEST_F(DamagedCheckpoint, AVersion1CheckpointReadsAsTheIdentityOrder) {
  ASSERT_NE(state_.dyn.order, identity_order(64));  // the run did sort its particles
  std::vector<RawEntry> v1;
  for (const RawEntry& e : split_entries(good_))
    if (e.name != "dyn/order") v1.push_back(e);
  spit(path_, seal(v1, 1));
  const Checkpoint ck = read_checkpoint(path_);
  EXPECT_EQ(ck.state.dyn.order, identity_order(64));
  RunState want = state_;
  want.dyn.order = identity_order(64);
  expect_same(want, ck.state);
  TaskRun run(ck.params, ck.state);  // and it runs on
  EXPECT_EQ(run.advance(300), 300);
  EXPECT_EQ(run.integrator().steps(), state_.dyn.step + 300);

  spit(path_, seal(v1));
  std::string msg = error_of([&] { read_checkpoint(path_); });
  EXPECT_NE(msg.find("missing entry 'dyn/order'"), std::string::npos) << msg;
  const std::int64_t twice = state_.dyn.order[4];
  for (const std::int64_t bad : {twice, std::int64_t(-1), std::int64_t(64)}) {
    std::vector<RawEntry> e = split_entries(good_);
    for (RawEntry& r : e)
      if (r.name == "dyn/order") std::memcpy(&r.data[8 * 3], &bad, 8);  // a label twice, or none
    spit(path_, seal(e));
    msg = error_of([&] { read_checkpoint(path_); });
    EXPECT_NE(msg.find("'dyn/order' is not a permutation of the 64 particles"), std::string::npos)
        << bad << ": " << msg;
  }
}

TEST_F(DamagedCheckpoint, WrongLengthMissingAndUnknownEntriesAreRefused) {
  const std::vector<RawEntry> entries = split_entries(good_);
  auto with = [&](auto edit) {
    std::vector<RawEntry> e = entries;
    edit(e);
    spit(path_, seal(e));
    return error_of([&] { read_checkpoint(path_); });
  };
  std::string msg = with([](std::vector<RawEntry>& e) {
    for (RawEntry& r : e)
      if (r.name == "config/y") r.count -= 1, r.data.resize(r.data.size() - 8);
  });
  EXPECT_NE(msg.find("array 'config/y' has 63 values, expected 64"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) {
    for (RawEntry& r : e)
      if (r.name == "list/ux") r.count += 1, r.data += std::string(8, '\0');
  });
  EXPECT_NE(msg.find("array 'list/ux' has 65 values, expected 64"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) {
    for (std::size_t k = 0; k < e.size(); ++k)
      if (e[k].name == "dyn/dnx") e.erase(e.begin() + long(k));
  });
  EXPECT_NE(msg.find("missing entry 'dyn/dnx'"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) { e.push_back({"future/thing", 1, 0, ""}); });
  EXPECT_NE(msg.find("unknown entry 'future/thing'"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) {
    const double two = 2;
    for (RawEntry& r : e)
      if (r.name == "params/N") r.data.assign(reinterpret_cast<const char*>(&two), 8);
  });
  EXPECT_NE(msg.find("holds 64 particles but its parameters say N = 2"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) {
    for (RawEntry& r : e)
      if (r.name == "dyn/step") r.type = 1;
  });
  EXPECT_NE(msg.find("entry 'dyn/step' is f64, expected i64"), std::string::npos) << msg;
  msg = with([](std::vector<RawEntry>& e) {
    for (RawEntry& r : e)
      if (r.name == "prov/isa") r.count = 1000000;
  });
  EXPECT_NE(msg.find("payload damaged"), std::string::npos) << msg;
}

TEST_F(CheckpointTest, SecondWriteKeepsTheFirstAsPrev) {
  const TaskParams p = small_task();
  TaskRun run(p);
  run.advance(100);
  const RunState first = run.state();
  run.advance(100);
  const RunState second = run.state();
  const std::string path = file("run.chk");
  write_checkpoint(path, p, first, provenance());
  EXPECT_FALSE(fs::exists(path + ".prev"));
  write_checkpoint(path, p, second, provenance());
  expect_same(second, read_checkpoint(path).state);
  expect_same(first, read_checkpoint(path + ".prev").state);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(CheckpointTest, WriteIntoAMissingDirectoryThrowsAndLeavesNothing) {
  const TaskParams p = small_task();
  TaskRun run(p);
  const std::string path = file("no/such/dir/run.chk");
  const std::string msg = error_of([&] { write_checkpoint(path, p, run.state(), provenance()); });
  EXPECT_NE(msg.find("checkpoint '" + path + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::strerror(ENOENT)), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(file("no")));
}

TEST_F(CheckpointTest, FailedWriteLeavesThePreviousCheckpoints) {
  const TaskParams p = small_task();
  TaskRun run(p);
  run.advance(50);
  const RunState first = run.state();
  run.advance(50);
  const RunState second = run.state();
  run.advance(2600);  // a larger state (the series has rows)
  const RunState third = run.state();
  const std::string path = file("run.chk");
  write_checkpoint(path, p, first, provenance());
  write_checkpoint(path, p, second, provenance());
  const std::size_t size = fs::file_size(path);

  // A full disk, simulated by a file-size limit: the write fails part way (EFBIG).
  struct rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = rlim_t(size / 2);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = error_of([&] { write_checkpoint(path, p, third, provenance()); });
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  ::signal(SIGXFSZ, old_handler);

  EXPECT_NE(msg.find("checkpoint '" + path + "': cannot write '" + path + ".tmp'"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find(std::strerror(EFBIG)), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(CheckpointTest, KillMidWriteNeverDestroysTheLastGoodCheckpoint) {
  const TaskParams p = small_task();
  TaskRun run(p);
  run.advance(2600);
  const RunState a = run.state();
  run.advance(10);
  const RunState b = run.state();
  const std::string path = file("run.chk");
  write_checkpoint(path, p, a, provenance());
  for (int trial = 0; trial < 12; ++trial) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {  // writes for ever, alternating the two states, until killed
      try {
        for (long k = 0;; ++k) write_checkpoint(path, p, k % 2 ? a : b, provenance());
      } catch (...) {
      }
      ::_exit(1);  // never back into the test runner
    }
    ::usleep(useconds_t(2000 + 1500 * trial));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    std::string warning;
    const std::optional<Checkpoint> ck = find_checkpoint(path, &warning);
    ASSERT_TRUE(ck.has_value());
    EXPECT_EQ(warning, "");  // the main file is always complete
    const long long step = ck->state.dyn.step;
    ASSERT_TRUE(step == a.dyn.step || step == b.dyn.step);
    expect_same(step == a.dyn.step ? a : b, ck->state);
  }
}

TEST_F(CheckpointTest, FindCheckpointFallsBackToPrev) {
  const TaskParams p = small_task();
  TaskRun run(p);
  run.advance(100);
  const RunState first = run.state();
  run.advance(100);
  const RunState second = run.state();
  const std::string path = file("run.chk");
  std::string warning = "stale";

  EXPECT_FALSE(find_checkpoint(path, &warning).has_value());  // nothing yet: a fresh start
  EXPECT_EQ(warning, "");

  write_checkpoint(path, p, first, provenance());
  write_checkpoint(path, p, second, provenance());
  auto ck = find_checkpoint(path, &warning);
  ASSERT_TRUE(ck);
  expect_same(second, ck->state);
  EXPECT_EQ(warning, "");

  // Main file corrupted: the previous one, with a warning that says why.
  std::string data = slurp(path);
  data[data.size() / 3] ^= 0x40;
  spit(path, data);
  ck = find_checkpoint(path, &warning);
  ASSERT_TRUE(ck);
  expect_same(first, ck->state);
  EXPECT_NE(warning.find("checksum mismatch"), std::string::npos) << warning;
  EXPECT_NE(warning.find(path + ".prev"), std::string::npos) << warning;

  // Main file missing (a kill between the renames where there are no hard links).
  fs::remove(path);
  ck = find_checkpoint(path, &warning);
  ASSERT_TRUE(ck);
  expect_same(first, ck->state);
  EXPECT_NE(warning.find("missing"), std::string::npos) << warning;

  // Both unusable: refused, naming both problems (never a silent fresh start).
  spit(path, data);
  spit(path + ".prev", data.substr(0, 100));
  std::string msg = error_of([&] { find_checkpoint(path, &warning); });
  EXPECT_NE(msg.find("checksum mismatch"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  fs::remove(path + ".prev");
  msg = error_of([&] { find_checkpoint(path, &warning); });
  EXPECT_NE(msg.find("no previous checkpoint"), std::string::npos) << msg;
}

// ---- the atomic-write helper on its own ----

using AtomicFileTest = TempDir;

TEST_F(AtomicFileTest, ReplacesAtomicallyAndKeepsPrevious) {
  const std::string path = file("a.txt");
  atomic_write_file(path, "one", "test");
  EXPECT_EQ(slurp(path), "one");
  EXPECT_FALSE(fs::exists(path + ".prev"));
  atomic_write_file(path, "two", "test", /*keep_previous=*/true);
  EXPECT_EQ(slurp(path), "two");
  EXPECT_EQ(slurp(path + ".prev"), "one");
  atomic_write_file(path, "three", "test");  // without keep_previous .prev is left alone
  EXPECT_EQ(slurp(path), "three");
  EXPECT_EQ(slurp(path + ".prev"), "one");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(AtomicFileTest, AbandonedWriteRemovesTheTemporaryOnly) {
  const std::string path = file("a.txt");
  atomic_write_file(path, "old", "test");
  {
    AtomicFile f(path, "test");
    f.write("new, never committed");
    EXPECT_TRUE(fs::exists(path + ".tmp"));
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(slurp(path), "old");
}

TEST_F(AtomicFileTest, CommitsAFileWrittenByOtherMeans) {
  const std::string path = file("r.h5");
  atomic_write_file(path, "old", "test");
  spit(temp_path(path), "written by a library");
  commit_temp_file(path, "results", /*keep_previous=*/true);
  EXPECT_EQ(slurp(path), "written by a library");
  EXPECT_EQ(slurp(previous_path(path)), "old");
  const std::string msg = error_of([&] { commit_temp_file(path, "results", false); });
  EXPECT_NE(msg.find("results '" + path + "': cannot open '" + path + ".tmp'"), std::string::npos)
      << msg;
}

TEST(AtomicFileNames, DirectoryOf) {
  EXPECT_EQ(directory_of("run.chk"), ".");
  EXPECT_EQ(directory_of("/run.chk"), "/");
  EXPECT_EQ(directory_of("a/b/run.chk"), "a/b");
}

}  // namespace
}  // namespace sphero
