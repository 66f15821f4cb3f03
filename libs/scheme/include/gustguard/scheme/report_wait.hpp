#pragma once
// Whether the preview_nmpc worker in lockstep may solve without the gust sensor's newest report
// (docs/architecture.md, "Gust reports"). It waits while a report the sensor makes up to the
// solve's sample is missing and the sensor's writer is matched, for at most the patience (a
// sensor killed outright stays matched until its lease ends, longer than the plant waits for a
// tick); then it takes the sensor as lost and predicts with the decay law (a counted fallback)
// until the sensor reports again. Realtime never waits: it solves with the reports it has.
//
// A wall-clock patience, as indi's with a silent worker (PlanHolder's lost_patience_s, 2 s), and
// below it, so that indi keeps the worker's plans while the worker waits for a lost sensor.
namespace gustguard::scheme {

class ReportWait {
 public:
  static constexpr double kPatienceS = 1.0;  // [s]
  enum class Verdict {
    kSolve,  // nothing is missing, or nobody is there to send it, or the sensor is lost
    kWait,   // a report is missing from a sensor that is there: within the patience
    kLost,   // the patience ran out just now: solve; the sensor is taken as lost
  };

  explicit ReportWait(double patience_s = kPatienceS) : patience_s_(patience_s) {}

  // missing: a report the sensor makes up to the solve's sample is not in yet; matched: the
  // sensor's writer is matched; now_s [s]: a steady clock.
  Verdict check(bool missing, bool matched, double now_s) {
    if (lost_ || !missing || !matched) {
      waiting_ = false;
      return Verdict::kSolve;
    }
    if (!waiting_) since_s_ = now_s;
    waiting_ = true;
    if (now_s - since_s_ < patience_s_) return Verdict::kWait;
    lost_ = true;
    waiting_ = false;
    return Verdict::kLost;
  }
  // A report arrived. True if the sensor was lost: it reports again, and solves wait again.
  bool on_report() {
    const bool was_lost = lost_;
    lost_ = false;
    return was_lost;
  }
  bool waiting() const { return waiting_; }  // the last check said kWait
  bool lost() const { return lost_; }
  double patience_s() const { return patience_s_; }

 private:
  double patience_s_;
  bool waiting_ = false, lost_ = false;
  double since_s_ = 0.0;  // [s] when the current wait began
};

}  // namespace gustguard::scheme
