// `coverbal perform`'s engine: one MURML utterance performed on the simulated robot in one
// process, deterministically, and measured.
//
//   MURML file ─► (study condition transform) ─► parse, bind placeholders ─► espeak-ng speech ─►
//   UtterancePlanner::plan (chunks, phases, motor plan, frames) ─► SimHarness (the target's
//   controller on CiA 402 drives over virtual CAN and the Simbody plant, lock-step) ─► trace ─►
//   measurements (stroke onsets, wrist tracking, limit and supervisor events) ─► output folder.
//
// Output folder: speech.wav, trace.csv, timeline.json, summary.json, wrists.svg (plan against
// executed wrist x, y, z: the paper's Fig. 8 view), timeline.svg (words, chunks, gesture phases:
// its Fig. 7 view). Configure-time host code; throws PerformError with a message naming
// file:line where there is one.
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "host/conditions/conditions.hpp"
#include "host/perform/bml_feedback.hpp"
#include "host/perform/sim_controller_factory.hpp"
#include "host/perform/stroke_fidelity.hpp"
#include "host/perform/stroke_onset.hpp"
#include "host/scheduler/runtime_scheduler.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "host/speech/speech_source.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::perform {

// A failure of the job (bad input, I/O). `usage` marks a usage error (exit code 2).
class PerformError : public std::runtime_error {
 public:
  explicit PerformError(const std::string& what, bool usage = false)
      : std::runtime_error(what), usage_(usage) {}
  bool usage() const { return usage_; }

 private:
  bool usage_;
};

struct PerformOptions {
  std::string murml_path;
  std::size_t utterance = 0;  // index into the document's utterances
  std::string out_dir;        // created if missing
  conditions::Condition condition = conditions::Condition::kCongruent;
  std::string scenario_path;  // incongruent: the study scenario naming the variants
  std::map<std::string, std::string> bindings;  // $NAME placeholders
  // Gesture lexicons the utterance refers to (--lexicon), besides those next to murml_path.
  std::vector<std::string> lexicons;
  // The speech: espeak-ng with a voice, or --durations/--audio made by another TTS.
  speech::SpeechSource speech;
  scheduler::PlannerConfig planner;
  std::string urdf_path, hardware_path;  // empty: the reference robot
  std::string sim_config_path;           // empty: sim/config/default_sim.json
  ControllerKind controller = ControllerKind::kTarget;
  StrokeOnsetCriterion onset;
  double epoch_s = 0.5;   // plan time 0 this far into the simulation (drives boot and enable)
  double settle_s = 0.5;  // simulated after the utterance's last activity
  // Every study condition of an utterance speaks the same audio: the speech takes the pauses the
  // gesture conditions need (the unimodal one too), so a condition never changes the speech.
  bool same_speech_across_conditions = true;
  // Run-time production (scheduler::RuntimeScheduler): each chunk's blackboard steps as the
  // utterance plays, frames are produced at the sampling rate from the motor plan and, with
  // `feedback`, the rest of a preparation is re-timed where the measured wrist runs behind the
  // robot's response model. false: the batch plan's frames, open loop, as sampled (sampling
  // strategy honoured), blackboards as planned. Feedback is off by default: measured, it helps
  // where the calibration does not fit the plant and costs where it does (docs/scheduler.md).
  bool runtime = true;
  bool feedback = false;
  // Run time: retractions (joint-space moves from a hold) re-planned from the arm's measured
  // joints when their first frame is produced, and with replan_preparations the preparations
  // from rest or a hold too (RuntimeConfig::replan_moves, replan_preparations). false: as
  // planned, from the planner's own model of the arm's configuration.
  bool replan_moves = true;
  bool replan_preparations = false;
};

struct ArmOnset {
  int side = 1;  // model::Side
  Eigen::Vector3d p_star_W = Eigen::Vector3d::Zero();
  StrokeOnsetMeasurement measured;
  std::optional<double> path_lag_s;  // velocityAlignmentLag over the preparation (s, + late)
  StrokeFidelity stroke;             // the stroke phase (stroke_fidelity.hpp)
};

// A keyframed head's key at which the planned path of one of its joints turns (an interior key
// above or below both neighbours, by more than 0.5 degrees), and the plant's extreme of that
// joint after it: between the midpoint to the previous key and the next key (the head follows
// the keys late, its command a first-order lag of the gaze). Plan time (executed, s), rad.
struct HeadKeyOutcome {
  int key = 0;  // 1-based, in the animation's order
  std::string joint;
  double planned_t_s = 0.0;  // the key's executed time (its command time + the command lead)
  double planned_rad = 0.0;
  std::optional<double> executed_t_s;  // nullopt: no trace samples there
  double executed_rad = 0.0;
  double errorRad() const { return executed_rad - planned_rad; }
  std::optional<double> lagS() const {
    if (!executed_t_s) return std::nullopt;
    return *executed_t_s - planned_t_s;
  }
};

struct GestureOutcome {
  std::string id;
  std::string effectors;  // "right arm", "both arms", "head", ...
  // The onset the stroke is judged against (s): its affiliate's, its absolute <timing>'s, or
  // for a bare gesture the planned onset (as soon as prepared); `onset_goal` says which.
  double affiliate_onset_s = 0.0;
  std::string onset_goal = "affiliate";  // scheduler::toString(OnsetGoal)
  double planned_stroke_onset_s = 0.0;
  double preparation_start_s = 0.0;
  double stroke_end_s = 0.0, hold_end_s = 0.0, retraction_end_s = 0.0;
  bool retracts = true;
  // The preparation comes to rest in the stroke start (scheduler::PlannedGesture).
  bool arrives_at_rest = false;
  std::vector<ArmOnset> arms;             // one per arm the gesture moves
  std::vector<HeadKeyOutcome> head_keys;  // a keyframed head's turning keys
  // The stroke has begun when every arm it moves is at its stroke start: the latest arm's onset.
  // nullopt: missed by some arm, or the gesture moves no arm (head only).
  std::optional<double> executed_stroke_onset_s;
  // The executed preparation's timing independent of static position error (stroke_onset.hpp):
  // the latest arm's velocity-alignment lag behind the plan, s.
  std::optional<double> path_lag_s;
  // The stroke's fidelity over its arms (stroke_fidelity.hpp): the latest arm's executed stroke
  // end, the error of the arm farthest from its planned end (s, + late), the worst arm's
  // stroke-phase wrist RMS and max (m) and the latest arm's stroke path lag. The stroke end is
  // nullopt where an arm missed it or the stroke is shorter than the onset criterion's radius.
  std::optional<double> executed_stroke_end_s, stroke_end_error_s, stroke_path_lag_s;
  bool stroke_end_missed = false;
  double stroke_rms_m = 0.0, stroke_max_m = 0.0;
  // Within issue 21's goals: stroke RMS ≤ 15 mm and stroke end within ±30 ms (where it has one).
  bool strokeFaithful() const {
    if (arms.empty()) return true;
    if (stroke_end_missed || stroke_rms_m > kStrokeRmsGoal_m) return false;
    return !stroke_end_error_s || std::abs(*stroke_end_error_s) <= kStrokeEndGoal_s;
  }
  std::string note;  // why there is no executed onset, or what is special
  // The sync error: executed stroke onset minus the affiliate's onset (s; + late). Where the
  // scheduler had to plan the stroke late (a late_stroke adaptation) that lateness is in it.
  std::optional<double> errorS() const {
    if (!executed_stroke_onset_s) return std::nullopt;
    return *executed_stroke_onset_s - affiliate_onset_s;
  }
};

struct TrackingError {
  int side = 1;
  std::size_t samples = 0;
  double rms_m = 0.0, max_m = 0.0, max_at_s = 0.0;
};

struct PerformResult {
  std::string murml_path, out_dir, condition, controller;
  std::string robot = "the simulated robot";  // where it was performed
  bool forward_model = true;
  std::string utterance_text;
  std::string voice;  // "espeak-ng en at 175 wpm", "external …", "none (gesture-only utterance)"
  double audio_s = 0.0, pause_s = 0.0, plan_end_s = 0.0, sim_s = 0.0;
  // Inserted silence before the first word (the robot lifts its arm before it speaks) and the
  // longest single pause after it (s): the speech's fluency.
  double pause_before_first_word_s = 0.0, max_pause_after_first_word_s = 0.0;
  double epoch_s = 0.0, command_lead_s = 0.0;
  double frame_lead_s = 0.0;  // frames handed to the controller this long before their time
  std::size_t frames = 0, chunks = 0, trace_rows = 0;
  std::vector<GestureOutcome> gestures;
  // A BML block's progress (bml_feedback.hpp): empty for MURML.
  std::vector<BmlSyncPoint> bml_feedback;
  std::vector<TrackingError> tracking;  // per active arm, actual vs plan in executed time
  std::vector<std::string> warnings;    // the planner's, in order
  std::vector<std::string> adaptations;
  // Events.
  std::int64_t limited_ticks = 0;
  std::size_t limit_episodes = 0;
  std::string worst_limit;  // "joint r_elbow 0.012 rad at 1.234 s"
  std::int64_t end_stop_clamps = 0;
  double max_joint_limit_excess_rad = 0.0;
  std::vector<std::string> supervisor_events;    // "0.000 s: STARTING → HOLDING"
  std::vector<std::string> controller_counters;  // "name=value" where the controller has them
  int last_drive_return = 0;
  std::map<std::string, std::string> files;  // role → path
  std::size_t plot_points_per_series = 0;    // of the actual series in wrists.svg
  // Run-time production: whether it ran, with feedback, how many corrections it made, and each
  // arm's lead over the plan at the end (s).
  bool runtime = false, feedback = false;
  int runtime_corrections = 0;
  int runtime_replanned_moves = 0;  // joint moves re-planned from the measured joints
  std::array<double, 2> arm_lead_s{0.0, 0.0};
  // Every feedback check's lateness behind the response model's path (s, < 0 ahead; measured
  // whether or not the feedback corrects).
  std::vector<double> lateness_s;
};

struct PerformProgress {
  std::string stage;  // "speech", "plan", "simulate", "measure", "write"
  double sim_time_s = 0.0, sim_duration_s = 0.0;
};
using ProgressFn = std::function<void(const PerformProgress&)>;

// Everything before the robot moves: the conditioned, bound utterance, its speech and its plan.
struct PreparedUtterance {
  std::string urdf_path, hardware_path;
  config::HardwareConfig hw;
  std::unique_ptr<model::RobotModel> robot;
  std::unique_ptr<scheduler::UtterancePlanner> planner;  // uses *robot
  scheduler::PlannedUtterance plan;
  std::string text;                   // the speech text
  std::string voice;                  // what spoke it (speech::speak's spoken_by), or none
  std::string bml_block;              // a BML block's id (its feedback's prefix); empty otherwise
  murml::Utterance utterance;         // as planned (after the condition and the lexicon)
  std::vector<std::string> warnings;  // parser, binding and planner warnings
  double command_lead_s = 0.0;        // frames run this much ahead of the executed motion
};
PreparedUtterance prepareUtterance(const PerformOptions& options, const ProgressFn& progress = {});
// The same for a host that performs utterance after utterance: `reuse` is an earlier result for
// the same robot (options' URDF and hardware paths, planner settings); its robot model and
// planner, configure-time work of tens of ms (the planner's workspace and IK feasibility
// tables), are kept instead of built again. Anything else in it is dropped. A `reuse` for
// other paths (or empty) is ignored.
PreparedUtterance prepareUtterance(const PerformOptions& options, PreparedUtterance reuse,
                                   const ProgressFn& progress = {});
std::vector<std::string> adaptationLines(const scheduler::PlannedUtterance& p);

// What every run reports of its prepared utterance, whatever performs it: the source, the
// condition, the speech text, warnings, adaptations and the plan's sizes and times.
void summariseUtterance(const PerformOptions& options, const PreparedUtterance& prepared,
                        PerformResult& r);
// Creates r.out_dir (and its parents) and writes the files every run has there: speech.wav and
// timeline.json (r.files["speech"], r.files["timeline"]). Throws PerformError.
void makeOutputFolder(const scheduler::PlannedUtterance& p, PerformResult& r);
// r.files[role] := r.out_dir/name; returns it.
const std::string& outputFile(PerformResult& r, const std::string& role, const std::string& name);

// The run-time scheduler's settings for a run of `options` whose plan time starts at start_s,
// its frames going out at least min_frame_lead_s ahead (DDS: the publisher's lead).
scheduler::RuntimeConfig runtimeConfig(const PerformOptions& options, double start_s,
                                       double min_frame_lead_s);
// What a run-time scheduler did, into r (frames, corrections, arm leads, lateness checks, its
// adaptations), and r.files["timeline"] rewritten with the blackboards as they ran. Throws
// PerformError when the file cannot be written.
void collectRuntime(const scheduler::PlannedUtterance& p, const scheduler::RuntimeScheduler& live,
                    PerformResult& r);

// Appends "name=value" lines (PerformResult::controller_counters' form) in the order given.
void appendNameValues(std::vector<std::string>& out,
                      std::initializer_list<std::pair<std::string_view, std::uint64_t>> values);

// Fills r.gestures (stroke onsets) and r.tracking from the actual wrist positions p_act_W
// sampled at plan times t_plan (increasing), against the plan; r.command_lead_s must be set.
// commanded: the run-time scheduler that produced the frames (its corrections and re-planned
// moves are what the arms were commanded); null: the plan as planned. The stroke onsets are
// judged against the plan as planned either way.
void measureMotion(const scheduler::PlannedUtterance& p, const std::vector<double>& t_plan,
                   const std::array<std::vector<Eigen::Vector3d>, 2>& p_act_W,
                   const StrokeOnsetCriterion& criterion, PerformResult& r,
                   const scheduler::RuntimeScheduler* commanded = nullptr);

// The MURML text after the condition's transform (unimodal: gestures stripped; incongruent: the
// scenario's variants). Throws PerformError.
std::string conditionedMurml(const PerformOptions& options);

// Runs everything and writes the output folder. Throws PerformError (or the planner's and
// harness's std::runtime_error, which name file:line).
PerformResult perform(const PerformOptions& options, const ProgressFn& progress = {});

// A new folder name under `parent`: parent/YYYYmmdd-HHMMSS-<stem>[-N] (UTC, not yet existing).
std::string defaultOutDir(const std::string& parent, const std::string& murml_path);

}  // namespace coverbal::perform
