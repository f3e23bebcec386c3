#include "sphero/measure/contact_measurement.hpp"

#include <cmath>
#include <limits>

#include "sphero/core/error.hpp"

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kPrefix = "contacts/";

double ratio(double a, double b) {
  return b > 0 ? a / b : kNaN;
}

}  // namespace

void ContactMeasurementOptions::validate() const {
  ContactAnalysisOptions{side_weight}.validate();
  if (cap_bins < 1 || cap_bins > 100000)
    throw Error("contact measurement: cap_bins must be in [1, 100000], got " +
                std::to_string(cap_bins));
  if (flat_bins < 1 || flat_bins > 100000)
    throw Error("contact measurement: flat_bins must be in [1, 100000], got " +
                std::to_string(flat_bins));
  if (theta_bins < 1 || theta_bins > 100000)
    throw Error("contact measurement: theta_bins must be in [1, 100000], got " +
                std::to_string(theta_bins));
  if (block_samples < 1) throw Error("contact measurement: block_samples must be >= 1, got 0");
}

static const ContactMeasurementOptions& validated(const ContactMeasurementOptions& o) {
  o.validate();
  return o;
}

ContactMeasurement::ContactMeasurement(double alpha, const ContactMeasurementOptions& options)
    : alpha_(alpha),
      options_(validated(options)),
      loc_all_(LocationBins(alpha, options.cap_bins, options.flat_bins), options.block_samples),
      loc_kept_(LocationBins(alpha, options.cap_bins, options.flat_bins), options.block_samples),
      orient_(options.theta_bins, options.block_samples),
      kept_(loc_all_.bins()),
      rattled_(loc_all_.bins()),
      values_(series_names().size(), kNaN) {}

const std::vector<std::string>& ContactMeasurement::series_names() {
  static const std::vector<std::string> names = {"contacts",       "z",
                                                 "z_no_rattlers",  "rattler_fraction",
                                                 "rattler_rounds", "frac_side_side",
                                                 "frac_tip_side",  "frac_tip_tip",
                                                 "wide_side_side", "p_side",
                                                 "loc_weight",     "loc_cos2",
                                                 "loc_sin2",       "loc_cos4",
                                                 "loc_sin4",       "loc_cos6",
                                                 "loc_sin6",       "s2",
                                                 "theta2"};
  return names;
}

void ContactMeasurement::observe(const Configuration& c, const NeighborList& nl, long long sample) {
  observe(c, nl.first(), nl.second(), sample);
}

void ContactMeasurement::observe(const Configuration& c, const std::vector<std::int32_t>& first,
                                 const std::vector<std::int32_t>& second, long long sample) {
  if (sample <= loc_all_.last_sample())
    throw Error("contact measurement: sample numbers must increase, got " + std::to_string(sample) +
                " after " + std::to_string(loc_all_.last_sample()));
  // One reduction that vectorises; the loop that names the particle only on failure.
  bool off = false;
  for (std::size_t p = 0; p < c.size(); ++p)
    off |= std::abs(c.A[p] - alpha_ * c.R[p]) > 1e-12 * c.R[p];
  for (std::size_t p = 0; off && p < c.size(); ++p) {
    if (std::abs(c.A[p] - alpha_ * c.R[p]) > 1e-12 * c.R[p])
      throw Error("contact measurement: particle " + std::to_string(p) +
                  " has A/R = " + std::to_string(c.A[p] / c.R[p]) +
                  ", but the measurement is set up for alpha = " + std::to_string(alpha_));
  }
  // Into sample_, reusing its storage (one buffer: the contact list is large and cache-cold
  // between samples). Should this throw, the half-filled sample is dropped.
  try {
    analyze_contacts(c, first, second, ContactAnalysisOptions{options_.side_weight}, sample_);
  } catch (...) {
    sample_ = ContactSample{};
    throw;
  }
  update(c, sample);
}

void ContactMeasurement::update(const Configuration& c, long long sample) {
  // Each end goes to the sample of contacts among non-rattlers or to that of the others; the
  // histogram of all contacts takes both. Points and side-to-side stretches are collected and
  // added together (their bins and means are computed for all at once), points first.
  kept_.clear();
  rattled_.clear();
  // Points go in batches of kBatch ends as they come (a batch's arrays stay in cache); stretches
  // are collected and added after all points, in arrays that only grow.
  constexpr std::size_t kBatch = 256;
  const std::size_t ends = 2 * sample_.contacts.size();
  for (Stretches& st : stretches_) {
    st.n = 0;
    for (std::vector<double>* v : {&st.lo, &st.hi, &st.f})
      if (v->size() < ends) v->resize(ends);
  }
  for (Points& pt : points_) {
    pt.n = 0;
    for (std::vector<double>* v : {&pt.arc, &pt.sa, &pt.sb, &pt.f}) v->resize(kBatch);
  }
  const auto add_points = [this](int k) {
    Points& pt = points_[std::size_t(k)];
    (k == 0 ? kept_ : rattled_)
        .add_points(pt.n, pt.arc.data(), pt.sa.data(), pt.sb.data(), pt.f.data(), 1.0);
    pt.n = 0;
  };
  for (const ContactRecord& r : sample_.contacts) {
    const int to = !sample_.rattler[std::size_t(r.i)] && !sample_.rattler[std::size_t(r.j)] ? 0 : 1;
    if (r.type == ContactType::SideToSide) {
      Stretches& st = stretches_[std::size_t(to)];
      for (const ContactEnd* e : {&r.at_i, &r.at_j}) {
        st.lo[st.n] = e->arc_lo, st.hi[st.n] = e->arc_hi, st.f[st.n] = r.force;
        ++st.n;
      }
    } else {
      Points& pt = points_[std::size_t(to)];
      if (pt.n + 2 > kBatch) add_points(to);
      for (const ContactEnd* e : {&r.at_i, &r.at_j}) {
        pt.arc[pt.n] = e->arc, pt.sa[pt.n] = e->sa, pt.sb[pt.n] = e->sb, pt.f[pt.n] = r.force;
        ++pt.n;
      }
    }
  }
  for (int k = 0; k < 2; ++k) {
    add_points(k);
    const Stretches& st = stretches_[std::size_t(k)];
    (k == 0 ? kept_ : rattled_).add_stretches(st.n, st.lo.data(), st.hi.data(), st.f.data(), 1.0);
  }
  loc_all_.add_sample(sample, kept_, &rattled_);
  loc_kept_.add_sample(sample, kept_);
  const NematicOrder order = orient_.add_sample(sample, c);

  totals_.samples += 1;
  totals_.particles += double(sample_.num_particles);
  totals_.rattlers += double(sample_.num_rattlers);
  totals_.weighted_contacts += sample_.weighted_contacts();
  totals_.weighted_contacts_kept += sample_.weighted_contacts_kept;
  for (std::size_t t = 0; t < 3; ++t) totals_.by_type[t] += double(sample_.by_type[t]);
  totals_.wide_side_to_side += double(sample_.wide_side_to_side);

  const bool located = alpha_ > 0;
  const double weight = kept_.weight() + rattled_.weight();
  values_ = {double(sample_.contacts.size()),
             sample_.z(),
             sample_.z_without_rattlers(),
             sample_.rattler_fraction(),
             double(sample_.rounds),
             sample_.type_fraction(ContactType::SideToSide),
             sample_.type_fraction(ContactType::TipToSide),
             sample_.type_fraction(ContactType::TipToTip),
             double(sample_.wide_side_to_side),
             located ? ratio(kept_.flat_weight() + rattled_.flat_weight(), weight) : kNaN,
             weight};
  for (std::size_t q = 0; q < kContactOrders.size(); ++q) {
    const std::complex<double> z = kept_.order(q) + rattled_.order(q);
    values_.push_back(located ? z.real() : kNaN);
    values_.push_back(located ? z.imag() : kNaN);
  }
  values_.push_back(order.S2);
  values_.push_back(order.theta2);
}

void ContactMeasurement::save(ArrayMap& out) const {
  out[kPrefix + "setup"] = {alpha_,
                            double(options_.side_weight),
                            double(options_.cap_bins),
                            double(options_.flat_bins),
                            double(options_.theta_bins),
                            double(options_.block_samples)};
  out[kPrefix + "totals"] = {totals_.samples,
                             totals_.particles,
                             totals_.rattlers,
                             totals_.weighted_contacts,
                             totals_.weighted_contacts_kept,
                             totals_.by_type[0],
                             totals_.by_type[1],
                             totals_.by_type[2],
                             totals_.wide_side_to_side};
  loc_all_.save(out, kPrefix + "location_all/");
  loc_kept_.save(out, kPrefix + "location_nr/");
  orient_.save(out, kPrefix + "orientation/");
}

void ContactMeasurement::load(const ArrayMap& in) {
  const auto get = [&](const std::string& name) -> const std::vector<double>& {
    return required(in, kPrefix + name, "contact measurement");
  };
  ArrayMap mine;
  save(mine);
  if (get("setup") != mine[kPrefix + "setup"])
    throw Error(
        "contact measurement: saved state was taken with another alpha or other options "
        "(side_weight, cap_bins, flat_bins, theta_bins, block_samples)");
  const std::vector<double>& t = get("totals");
  if (t.size() != 9) throw Error("contact measurement: saved totals have the wrong size");
  ContactLocationHistogram all = loc_all_, kept = loc_kept_;
  OrientationHistogram orient = orient_;
  all.load(in, kPrefix + "location_all/");
  kept.load(in, kPrefix + "location_nr/");
  orient.load(in, kPrefix + "orientation/");
  // Commit only when everything loaded.
  loc_all_ = all;
  loc_kept_ = kept;
  orient_ = orient;
  totals_ = {t[0], t[1], t[2], t[3], t[4], {t[5], t[6], t[7]}, t[8]};
  sample_ = ContactSample{};
  values_.assign(series_names().size(), kNaN);
}

void ContactMeasurement::results(ArrayMap& out) const {
  const LocationBins& bins = loc_all_.bins();
  out[kPrefix + "vartheta_edges"] = bins.angle_edges();
  out[kPrefix + "arc_edges"] = bins.arc_edges();
  out[kPrefix + "theta_edges"] = orient_.edges();
  const auto put_location = [&](const ContactLocationHistogram& h, const std::string& tag) {
    const LocationResult r = h.result();
    out[kPrefix + "P_" + tag] = r.P;
    out[kPrefix + "P_" + tag + "_error"] = r.P_error;
    out[kPrefix + "R_" + tag] = r.R;
    out[kPrefix + "R_" + tag + "_error"] = r.R_error;
    out[kPrefix + "P_side_" + tag] = {r.P_side, r.P_side_error};
    out[kPrefix + "C_" + tag] = {r.C.begin(), r.C.end()};
    out[kPrefix + "C_" + tag + "_error"] = {r.C_error.begin(), r.C_error.end()};
    out[kPrefix + "vartheta_m_" + tag] = {r.vartheta_m.begin(), r.vartheta_m.end()};
    out[kPrefix + "vartheta_m_" + tag + "_error"] = {r.vartheta_m_error.begin(),
                                                     r.vartheta_m_error.end()};
    out[kPrefix + "weight_" + tag] = {r.weight, r.points, double(r.blocks)};
  };
  put_location(loc_all_, "all");
  put_location(loc_kept_, "nr");
  const OrientationResult o = orient_.result();
  out[kPrefix + "P_theta"] = o.P;
  out[kPrefix + "P_theta_error"] = o.P_error;
  out[kPrefix + "S2"] = {o.S2, o.S2_error};
  out[kPrefix + "theta2"] = {o.theta2, o.theta2_error};

  const Totals& t = totals_;
  const double typed = 2 * t.by_type[2] + t.by_type[1] + t.by_type[0];
  const bool types = alpha_ > 0;
  out[kPrefix + "z_mean"] = {ratio(2 * t.weighted_contacts, t.particles)};
  out[kPrefix + "z_no_rattlers_mean"] = {
      ratio(2 * t.weighted_contacts_kept, t.particles - t.rattlers)};
  out[kPrefix + "rattler_fraction_mean"] = {ratio(t.rattlers, t.particles)};
  out[kPrefix + "type_fractions"] = {types ? ratio(2 * t.by_type[2], typed) : kNaN,
                                     types ? ratio(t.by_type[1], typed) : kNaN,
                                     types ? ratio(t.by_type[0], typed) : kNaN};
  out[kPrefix + "totals"] = {
      t.samples,    t.particles,  t.rattlers,   t.weighted_contacts, t.weighted_contacts_kept,
      t.by_type[0], t.by_type[1], t.by_type[2], t.wide_side_to_side};
}

}  // namespace sphero
