// Text forms of an initialization attempt: the log line and the CSV row.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "e2vins/estimator/initialization.h"

namespace e2vins {
namespace {

std::string figure(double value, const char* format) {
  if (!std::isfinite(value)) return "";
  char buf[48];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

}  // namespace

std::string describeInitAttempt(const InitAttempt& a) {
  const InitDiagnostics& d = a.diagnostics;
  std::ostringstream out;
  char head[64];
  std::snprintf(head, sizeof(head), "init attempt at t=%.3f: ", a.t);
  out << head;
  if (a.accepted) {
    out << "accepted";
    if (!a.message.empty()) out << ": " << a.message;
  } else {
    out << "refused at " << (d.refused_at.empty() ? "?" : d.refused_at) << ": " << a.message;
  }
  out << " [" << d.frames << " frames over " << figure(d.span_s, "%.2f") << " s, " << d.tracks << " tracks";
  if (a.tracks_left_out_dynamic > 0) out << " (" << a.tracks_left_out_dynamic << " more left out as dynamic)";
  if (std::isfinite(d.pair_parallax_px460)) out << ", parallax " << figure(d.pair_parallax_px460, "%.1f") << " px@460";
  if (std::isfinite(d.acc_excitation)) out << ", acceleration spread " << figure(d.acc_excitation, "%.2f") << " m/s^2";
  if (std::isfinite(d.scale)) {
    out << ", scale " << figure(d.scale, "%.4g") << " +- " << figure(100.0 * d.scale_rel_sigma, "%.1f") << " %";
  }
  out << "]";
  return out.str();
}

std::string initAttemptCsvHeader() {
  return "t,accepted,refused_at,frames,span_s,tracks,tracks_left_out_dynamic,pair_parallax_px460,"
         "acc_excitation,free_gravity_norm,free_scale,scale,scale_rel_sigma,message";
}

std::string initAttemptCsvRow(const InitAttempt& a) {
  const InitDiagnostics& d = a.diagnostics;
  std::string message = a.message;
  for (char& c : message)
    if (c == '"' || c == '\n') c = '\'';
  std::ostringstream out;
  out << figure(a.t, "%.9f") << ',' << (a.accepted ? 1 : 0) << ',' << d.refused_at << ',' << d.frames << ','
      << figure(d.span_s, "%.4f") << ',' << d.tracks << ',' << a.tracks_left_out_dynamic << ','
      << figure(d.pair_parallax_px460, "%.3f") << ',' << figure(d.acc_excitation, "%.4f") << ','
      << figure(d.free_gravity_norm, "%.4f") << ',' << figure(d.free_scale, "%.6g") << ','
      << figure(d.scale, "%.6g") << ',' << figure(d.scale_rel_sigma, "%.5f") << ",\"" << message << '"';
  return out.str();
}

}  // namespace e2vins
