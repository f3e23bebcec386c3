#include "sphero/io/checkpoint.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/io/atomic_file.hpp"

// Doubles and integers are copied as raw bytes; the format is little-endian.
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "sphero checkpoints are little-endian; this host is not (or its byte order is unknown)"
#endif
static_assert(sizeof(double) == 8, "IEEE-754 binary64 doubles required");

namespace sphero {
namespace {

constexpr char kMagic[8] = {'S', 'P', 'H', 'E', 'R', 'O', 'C', 'K'};
constexpr char kEndMagic[8] = {'S', 'P', 'H', 'E', 'R', 'O', 'N', 'D'};
constexpr std::size_t kHeaderSize = 24, kFooterSize = 24;

enum class Type : std::uint8_t { F64 = 1, I64 = 2, String = 3 };

const char* type_name(Type t) {
  switch (t) {
    case Type::F64:
      return "f64";
    case Type::I64:
      return "i64";
    case Type::String:
      return "string";
  }
  return "?";
}

std::string prefix(const std::string& path) {
  return "checkpoint '" + path + "': ";
}
[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw Error(prefix(path) + what);
}

// ---- writing ----

class Encoder {
 public:
  std::string buf;

  void raw(const void* p, std::size_t n) { buf.append(static_cast<const char*>(p), n); }
  void u8(std::uint8_t v) { raw(&v, 1); }
  void u32(std::uint32_t v) { raw(&v, 4); }
  void u64(std::uint64_t v) { raw(&v, 8); }

  void head(const std::string& name, Type t, std::size_t count) {
    u32(static_cast<std::uint32_t>(name.size()));
    raw(name.data(), name.size());
    u8(static_cast<std::uint8_t>(t));
    u64(count);
  }
  void f64(const std::string& name, const std::vector<double>& v) {
    head(name, Type::F64, v.size());
    raw(v.data(), v.size() * sizeof(double));
  }
  void f64(const std::string& name, double v) { f64(name, std::vector<double>{v}); }
  void i64(const std::string& name, long long v) {
    head(name, Type::I64, 1);
    const std::int64_t w = v;
    raw(&w, 8);
  }
  void i64(const std::string& name, const std::vector<std::int32_t>& v) {
    head(name, Type::I64, v.size());
    for (const std::int32_t x : v) {
      const std::int64_t w = x;
      raw(&w, 8);
    }
  }
  void str(const std::string& name, const std::string& s) {
    head(name, Type::String, s.size());
    raw(s.data(), s.size());
  }
};

// The per-particle arrays that must all have N entries, for the writer's consistency check.
void check_lengths(const std::string& path, const RunState& s) {
  const DynamicState& d = s.dyn;
  const std::size_t n = d.config.x.size();
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"config/y", &d.config.y},   {"config/ux", &d.config.ux},
      {"config/uy", &d.config.uy}, {"config/theta", &d.config.theta},
      {"config/R", &d.config.R},   {"config/A", &d.config.A},
      {"dyn/dnx", &d.dnx},         {"dyn/dny", &d.dny},
      {"list/x", &d.list_ref.x},   {"list/y", &d.list_ref.y},
      {"list/ux", &d.list_ref.ux}, {"list/uy", &d.list_ref.uy}};
  for (const auto& [name, v] : arrays)
    if (v->size() != n) {
      std::ostringstream m;
      m << prefix(path) << "cannot write an inconsistent state: '" << name << "' has " << v->size()
        << " entries for " << n << " particles";
      throw Error(m.str());
    }
  if (!d.order.empty() && !is_permutation(d.order, n))
    throw Error(prefix(path) +
                "cannot write an inconsistent state: 'dyn/order' is not a permutation of the " +
                std::to_string(n) + " particles");
}

// ---- reading ----

struct Entry {
  Type type = Type::F64;
  std::vector<double> f;
  std::vector<std::int64_t> i;
  std::string s;
  std::size_t count() const {
    return type == Type::F64 ? f.size() : type == Type::I64 ? i.size() : s.size();
  }
};

class Entries {
 public:
  explicit Entries(std::string path) : path_(std::move(path)) {}

  std::map<std::string, Entry> all;

  [[noreturn]] void fail(const std::string& what) const { throw Error(prefix(path_) + what); }

  const Entry& get(const std::string& name, Type t) {
    const auto it = all.find(name);
    if (it == all.end()) fail("missing entry '" + name + "'");
    if (it->second.type != t)
      fail("entry '" + name + "' is " + type_name(it->second.type) + ", expected " + type_name(t));
    used_.insert(name);
    return it->second;
  }
  const std::vector<double>& f64(const std::string& name, std::size_t n) {
    const Entry& e = get(name, Type::F64);
    if (e.f.size() != n) wrong_length(name, e.f.size(), n);
    return e.f;
  }
  double f64(const std::string& name) { return f64(name, 1)[0]; }
  std::int64_t i64(const std::string& name) {
    const Entry& e = get(name, Type::I64);
    if (e.i.size() != 1) wrong_length(name, e.i.size(), 1);
    return e.i[0];
  }
  const std::vector<std::int64_t>& i64(const std::string& name, std::size_t n) {
    const Entry& e = get(name, Type::I64);
    if (e.i.size() != n) wrong_length(name, e.i.size(), n);
    return e.i;
  }
  const std::string& str(const std::string& name) { return get(name, Type::String).s; }
  void use(const std::string& name) { used_.insert(name); }

  void check_all_used() const {
    for (const auto& [name, e] : all)
      if (!used_.count(name))
        fail("unknown entry '" + name + "' (written by a newer version of the code?)");
  }

 private:
  [[noreturn]] void wrong_length(const std::string& name, std::size_t have, std::size_t want) {
    std::ostringstream m;
    m << "array '" << name << "' has " << have << " values, expected " << want;
    fail(m.str());
  }
  std::string path_;
  std::set<std::string> used_;
};

class Decoder {
 public:
  Decoder(const std::string& path, const char* data, std::size_t n)
      : path_(path), p_(data), n_(n) {}

  bool done() const { return pos_ == n_; }
  std::size_t pos() const { return pos_; }

  void raw(void* out, std::size_t k, const char* what) {
    if (k > n_ - pos_) {
      std::ostringstream m;
      m << prefix(path_) << "payload damaged: " << what << " at payload byte " << pos_
        << " runs past the end of the payload (" << n_ << " bytes)";
      throw Error(m.str());
    }
    if (k) std::memcpy(out, p_ + pos_, k);
    pos_ += k;
  }
  std::uint8_t u8(const char* what) {
    std::uint8_t v;
    raw(&v, 1, what);
    return v;
  }
  std::uint32_t u32(const char* what) {
    std::uint32_t v;
    raw(&v, 4, what);
    return v;
  }
  std::uint64_t u64(const char* what) {
    std::uint64_t v;
    raw(&v, 8, what);
    return v;
  }
  // Element count that must fit in what is left (guards the allocation against a huge count).
  std::size_t count(std::size_t elem_size, const std::string& name) {
    const std::uint64_t c = u64("entry count");
    if (c > (n_ - pos_) / elem_size) {
      std::ostringstream m;
      m << prefix(path_) << "payload damaged: entry '" << name << "' claims " << c
        << " values, more than the " << (n_ - pos_) << " bytes left";
      throw Error(m.str());
    }
    return static_cast<std::size_t>(c);
  }

 private:
  const std::string& path_;
  const char* p_;
  std::size_t n_, pos_ = 0;
};

void parse_entries(const std::string& path, const char* payload, std::size_t n, Entries& out) {
  Decoder d(path, payload, n);
  while (!d.done()) {
    const std::size_t at = d.pos();
    const std::uint32_t len = d.u32("entry name length");
    std::string name(len, '\0');
    d.raw(&name[0], len, "entry name");
    const std::uint8_t t = d.u8("entry type");
    Entry e;
    e.type = static_cast<Type>(t);
    switch (e.type) {
      case Type::F64:
        e.f.resize(d.count(8, name));
        d.raw(e.f.data(), e.f.size() * 8, "f64 array");
        break;
      case Type::I64:
        e.i.resize(d.count(8, name));
        d.raw(e.i.data(), e.i.size() * 8, "i64 array");
        break;
      case Type::String:
        e.s.resize(d.count(1, name));
        d.raw(&e.s[0], e.s.size(), "string");
        break;
      default: {
        std::ostringstream m;
        m << "payload damaged: entry '" << name << "' at payload byte " << at
          << " has unknown type " << unsigned(t);
        out.fail(m.str());
      }
    }
    if (!out.all.emplace(name, std::move(e)).second) out.fail("duplicate entry '" + name + "'");
  }
}

std::string read_all(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    const int e = errno;
    throw Error(prefix(path) + "cannot open: " + std::strerror(e));
  }
  std::string data;
  char chunk[1 << 16];
  std::size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) data.append(chunk, got);
  const bool bad = std::ferror(f) != 0;
  const int e = errno;
  std::fclose(f);
  if (bad) throw Error(prefix(path) + "cannot read: " + std::strerror(e));
  return data;
}

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(v));
  return b;
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

void write_checkpoint(const std::string& path, const TaskParams& params, const RunState& s,
                      const Provenance& prov, const std::string& earlier_builds) {
  check_lengths(path, s);
  Encoder e;
  e.raw(kMagic, 8);
  e.u32(kCheckpointFormatVersion);
  e.u32(0);
  e.u64(0);  // payload length, patched below

  for (const auto& [k, v] : params.to_map()) e.f64("params/" + k, v);

  const DynamicState& d = s.dyn;
  const Configuration& c = d.config;
  e.f64("config/L", c.box.L);
  e.f64("config/gamma", c.box.gamma);
  e.f64("config/x", c.x);
  e.f64("config/y", c.y);
  e.f64("config/ux", c.ux);
  e.f64("config/uy", c.uy);
  e.f64("config/theta", c.theta);
  e.f64("config/R", c.R);
  e.f64("config/A", c.A);
  e.f64("dyn/strain", d.strain);
  e.i64("dyn/step", d.step);
  e.f64("dyn/dnx", d.dnx);
  e.f64("dyn/dny", d.dny);
  e.i64("dyn/order", d.order.empty() ? identity_order(c.size()) : d.order);
  const NeighborList::Reference& r = d.list_ref;
  e.f64("list/x", r.x);
  e.f64("list/y", r.y);
  e.f64("list/ux", r.ux);
  e.f64("list/uy", r.uy);
  e.f64("list/L", r.L);
  e.f64("list/gamma", r.gamma);
  e.f64("list/strain", r.strain);
  e.i64("list/builds", r.builds);
  for (const auto& [k, v] : s.measurements) e.f64("meas/" + k, v);
  e.i64("relax/steps", s.relax.steps);
  e.f64("relax/min_r_over_d", s.relax.min_r_over_d);
  e.i64("relax/halvings", s.relax.halvings);
  e.i64("relax/reached", s.relax.reached ? 1 : 0);
  e.str("prov/code_version", prov.code_version);
  e.str("prov/version", prov.version);
  e.str("prov/compiler", prov.compiler);
  e.str("prov/build_type", prov.build_type);
  e.str("prov/build_flags", prov.build_flags);
  e.str("prov/isa", prov.isa);
  if (!earlier_builds.empty()) e.str("prov/earlier_builds", earlier_builds);

  const std::uint64_t payload = e.buf.size() - kHeaderSize;
  std::memcpy(&e.buf[16], &payload, 8);
  e.u64(payload);
  e.u64(fnv1a64(e.buf.data(), e.buf.size()));
  e.raw(kEndMagic, 8);

  AtomicFile f(path, "checkpoint", /*keep_previous=*/true);
  f.write(e.buf);
  f.commit();
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::string data = read_all(path);
  const std::size_t size = data.size();
  std::ostringstream m;

  if (size == 0) refuse(path, "empty file (truncated)");
  if (size < kHeaderSize) {
    m << "truncated: " << size << " bytes, shorter than the " << kHeaderSize << "-byte header";
    refuse(path, m.str());
  }
  if (std::memcmp(data.data(), kMagic, 8) != 0)
    refuse(path, "not a sphero checkpoint (bad magic; expected \"SPHEROCK\")");
  std::uint32_t version;
  std::memcpy(&version, data.data() + 8, 4);
  if (version != kCheckpointFormatVersion && version != 1) {
    m << "unsupported format version " << version << " (this build reads versions 1 to "
      << kCheckpointFormatVersion << ")";
    refuse(path, m.str());
  }
  std::uint64_t payload;
  std::memcpy(&payload, data.data() + 16, 8);
  const std::uint64_t room = size - kHeaderSize;  // what the payload and footer may occupy
  if (payload > room || room - payload < kFooterSize) {
    m << "truncated: the file has " << size << " bytes but its header promises a payload of "
      << payload << " bytes (" << kHeaderSize + payload + kFooterSize << " bytes in all)";
    refuse(path, m.str());
  }
  if (room - payload > kFooterSize) {
    m << "damaged: " << size << " bytes where the header promises "
      << kHeaderSize + payload + kFooterSize << " (trailing data or a damaged header)";
    refuse(path, m.str());
  }
  const char* footer = data.data() + kHeaderSize + payload;
  if (std::memcmp(footer + 16, kEndMagic, 8) != 0) refuse(path, "damaged footer (bad end magic)");
  std::uint64_t footer_payload, stored;
  std::memcpy(&footer_payload, footer, 8);
  std::memcpy(&stored, footer + 8, 8);
  if (footer_payload != payload) {
    m << "damaged: the header gives a payload of " << payload << " bytes, the footer "
      << footer_payload;
    refuse(path, m.str());
  }
  const std::uint64_t computed = fnv1a64(data.data(), kHeaderSize + payload + 8);
  if (computed != stored)
    refuse(path, "checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) +
                     "): the file is corrupted");

  Entries en(path);
  parse_entries(path, data.data() + kHeaderSize, static_cast<std::size_t>(payload), en);

  Checkpoint ck;
  ArrayMap pm;
  for (const auto& [k, v] : TaskParams{}.to_map()) pm[k] = {en.f64("params/" + k)};
  try {
    ck.params = TaskParams::from_map(pm);
  } catch (const Error& e) {
    refuse(path, e.what());
  }

  DynamicState& d = ck.state.dyn;
  Configuration& c = d.config;
  const std::size_t n = en.get("config/x", Type::F64).f.size();
  if (static_cast<long long>(n) != ck.params.N) {
    m << "holds " << n << " particles but its parameters say N = " << ck.params.N;
    refuse(path, m.str());
  }
  c.box.L = en.f64("config/L");
  c.box.gamma = en.f64("config/gamma");
  c.x = en.f64("config/x", n);
  c.y = en.f64("config/y", n);
  c.ux = en.f64("config/ux", n);
  c.uy = en.f64("config/uy", n);
  c.theta = en.f64("config/theta", n);
  c.R = en.f64("config/R", n);
  c.A = en.f64("config/A", n);
  d.strain = en.f64("dyn/strain");
  d.step = en.i64("dyn/step");
  d.dnx = en.f64("dyn/dnx", n);
  d.dny = en.f64("dyn/dny", n);
  if (version >= 2) {
    const std::vector<std::int64_t>& o = en.i64("dyn/order", n);
    d.order.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      d.order[k] = o[k] >= 0 && o[k] < std::int64_t(n) ? std::int32_t(o[k]) : -1;
    if (!is_permutation(d.order, n))
      refuse(path, "'dyn/order' is not a permutation of the " + std::to_string(n) + " particles");
  } else {
    d.order = identity_order(n);  // version 1 kept particles in the user's order
  }
  NeighborList::Reference& r = d.list_ref;
  r.x = en.f64("list/x", n);
  r.y = en.f64("list/y", n);
  r.ux = en.f64("list/ux", n);
  r.uy = en.f64("list/uy", n);
  r.L = en.f64("list/L");
  r.gamma = en.f64("list/gamma");
  r.strain = en.f64("list/strain");
  r.builds = en.i64("list/builds");
  const std::string meas = "meas/";
  for (auto it = en.all.lower_bound(meas);
       it != en.all.end() && it->first.compare(0, meas.size(), meas) == 0; ++it) {
    if (it->second.type != Type::F64)
      refuse(path, "entry '" + it->first + "' is " + type_name(it->second.type) + ", expected f64");
    ck.state.measurements[it->first.substr(meas.size())] = it->second.f;
    en.use(it->first);
  }
  ck.state.relax.steps = en.i64("relax/steps");
  ck.state.relax.min_r_over_d = en.f64("relax/min_r_over_d");
  ck.state.relax.halvings = static_cast<int>(en.i64("relax/halvings"));
  ck.state.relax.reached = en.i64("relax/reached") != 0;
  Provenance& p = ck.provenance;
  p.code_version = en.str("prov/code_version");
  p.version = en.str("prov/version");
  p.compiler = en.str("prov/compiler");
  p.build_type = en.str("prov/build_type");
  p.build_flags = en.str("prov/build_flags");
  p.isa = en.str("prov/isa");
  if (en.all.count("prov/earlier_builds")) ck.earlier_builds = en.str("prov/earlier_builds");
  en.check_all_used();
  return ck;
}

std::optional<Checkpoint> find_checkpoint(const std::string& path, std::string* warning) {
  if (warning) warning->clear();
  const std::string prev = previous_path(path);
  const bool have_main = exists(path);
  std::string main_problem;
  if (have_main) {
    try {
      return read_checkpoint(path);
    } catch (const Error& e) {
      main_problem = e.what();
    }
  } else {
    main_problem = prefix(path) + "missing";
  }
  if (!exists(prev)) {
    if (!have_main) return std::nullopt;  // nothing saved yet: a fresh start
    throw Error(main_problem + "; there is no previous checkpoint '" + prev + "' to fall back to");
  }
  try {
    Checkpoint ck = read_checkpoint(prev);
    if (warning) *warning = main_problem + "; resuming from the previous checkpoint '" + prev + "'";
    return ck;
  } catch (const Error& e) {
    throw Error(main_problem + "; the previous checkpoint is unusable too: " + e.what());
  }
}

}  // namespace sphero
