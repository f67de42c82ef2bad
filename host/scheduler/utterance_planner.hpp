// The scheduler's whole job for one utterance: MURML (parsed, placeholders bound) plus its
// synthesised speech → chunks on blackboards, the cross-modal timing (stroke on affiliate,
// forward model, coarticulation, speech delays), the motor plan, and the frame stream for the
// target. Configure-time host code; not for the RT path.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "host/motor/frame_sampler.hpp"
#include "host/motor/motor_planner.hpp"
#include "host/util/job_runner.hpp"
#include "host/murml/document.hpp"
#include "host/murml/task_space.hpp"
#include "host/scheduler/blackboard.hpp"
#include "host/scheduler/chunk_timing.hpp"
#include "host/scheduler/forward_model.hpp"
#include "host/scheduler/gesture_form.hpp"
#include "host/speech/speech_input.hpp"
#include "host/speech/utterance.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/ik/dls_ik.hpp"

namespace coverbal::scheduler {

struct PlannerConfig {
  double stroke_lead_s = 0.0;  // stroke onset before the affiliate onset (≥ 0)
  bool use_forward_model = true;
  bool allow_early_start = true;
  // The longest pause inserted into the speech after its first word (s; TimingConfig).
  double max_speech_pause_s = 0.30;
  // The stroke onset is the time the wrist is within this radius (m) of its stroke start
  // (perform::StrokeOnsetCriterion measures the executed onset the same way): the motor
  // program's stroke begins when the hand arrives, PlannedGesture::arrival_s later. 0: the
  // stroke onset is the arrival itself.
  double onset_radius_m = 0.01;
  // Whether a gesture keeps its arm until its motor program's stroke has ended, its arrival
  // included (GestureTimingInput::arrival_s), before a transition into the next gesture may
  // start. false (as before): the arm is handed over at the planned hold's end, which for a
  // posture whose hold is cut comes before the hand has come to rest in it (the transition cuts
  // its way in short, and its onset comes late or is missed). Measured over the sync bench
  // (docs/PERFORMANCE.md, session 9): on, fewer strokes missed on 9 of 11 configurations
  // (default 8 -> 6) but more within on only 6, and the mean |error| about doubles (default
  // 80 -> 172 ms), as the time the postures keep is taken from the next gestures; so off until
  // the hand-over is decided at run time (issue 20).
  bool hold_arm_through_arrival = false;
  // Strokes the body can follow (stroke_fit.hpp, issue 21): each moving stroke whose commands
  // the target's IK and joint limiter would not keep on its path is slowed, else made smaller
  // (slower_stroke, smaller_stroke adaptations). false: every stroke as given (for comparison).
  bool fit_strokes = true;
  ForwardModelConfig forward;
  motor::SamplingOptions sampling;
};

struct Chunk {
  std::size_t first_word = 0, word_count = 0;  // into the speech's words
  std::size_t first_phrase = 0;                // intonation phrase it starts with
  bool starts_phrase = true;                   // a pause can be inserted before it
  int gesture = -1;                            // index into PlannedUtterance::gestures
};

// What a gesture's stroke onset is timed by: its affiliate in the speech (ACE <affiliate>, BML
// sync references), ACE's absolute <timing onset end> (s from the utterance's start), or
// nothing (a bare gesture: its stroke starts as soon as its preparation allows).
enum class OnsetGoal { kAffiliate, kTiming, kNone };
const char* toString(OnsetGoal g);  // "affiliate", "timing", "none"

struct PlannedGesture {
  std::string id;
  int chunk = -1;
  GestureForm form;
  GesturePhases phases;         // executed plan times (s), after inserted pauses
  double command_lead_s = 0.0;  // the commands (frames) run this much earlier
  double preparation_s = 0.0;   // predicted preparation duration used
  // From the stroke onset (the wrist within PlannerConfig::onset_radius_m of its stroke start)
  // to the motor program's stroke start, where the preparation arrives (s, ≥ 0). The motor
  // program's stroke begins at phases.stroke_start_s − command_lead_s + arrival_s.
  double arrival_s = 0.0;
  // The preparation comes to rest in the stroke start (a posture, a keyframe animation's first
  // key) rather than flowing into a moving stroke: the forward model's rest arrival applies.
  bool arrives_at_rest = false;
  // phases.affiliate_onset_s is the onset this goal asks for (shifted by inserted pauses).
  OnsetGoal onset_goal = OnsetGoal::kAffiliate;
};

struct PlannedUtterance {
  speech::Utterance speech;  // with every inserted pause
  std::vector<Chunk> chunks;
  TimingPlan timing;
  std::vector<PlannedGesture> gestures;
  motor::MotorPlan motion;
  std::vector<frames::TaskFrame> frames;
  motor::SamplingReport sampling;
  std::vector<Blackboard> blackboards;
  std::vector<std::string> warnings;
  double end_s = 0.0;  // last activity (speech or motion), plan time
  // Silence inserted before each intonation phrase of the speech (s; index = phrase).
  std::vector<double> phrase_pauses_s;
};

class UtterancePlanner {
 public:
  // Throws for a robot without the needed chains (from the components it builds).
  UtterancePlanner(const model::RobotModel& robot, const config::HardwareConfig& hardware,
                   PlannerConfig config = {});
  UtterancePlanner(const UtterancePlanner&) = delete;  // components point at robot_
  UtterancePlanner& operator=(const UtterancePlanner&) = delete;

  const PlannerConfig& config() const { return config_; }
  const murml::TaskSpace& taskSpace() const { return task_space_; }
  ForwardModel& forwardModel() { return forward_; }
  const motor::MotorPlanner& motorPlanner() const { return *motor_; }

  // The speech of an utterance as the synthesiser's input (text and markers). Utterances with
  // several <specification>s are read one after another.
  static speech::SpeechInput speechInput(const murml::Utterance& u);

  // Plans the utterance. `synthesized` is the speech of speechInput(u) (any backend); pauses are
  // inserted into it. Throws std::runtime_error naming file:line for what cannot be planned
  // (an affiliate naming a marker the speech lacks, an unbound placeholder).
  PlannedUtterance plan(const murml::Utterance& u, speech::Utterance synthesized) const;
  // The same with required pauses: phrase_pauses_s[k] (s) of silence before the speech's
  // intonation phrase k at least (PlannedUtterance::phrase_pauses_s of other performances of the
  // same speech: ChunkTimingInput::min_pause_s). Shorter or empty: none beyond.
  PlannedUtterance plan(const murml::Utterance& u, speech::Utterance synthesized,
                        const std::vector<double>& phrase_pauses_s) const;

  // The timeline (chunks, states, phases, words, adaptations) as JSON.
  static std::string timelineJson(const PlannedUtterance& p);
  // The same with the blackboards as they ran (RuntimeScheduler: one per chunk, states at the
  // times they happened) and the run time's adaptations after the plan's.
  static std::string timelineJson(const PlannedUtterance& p,
                                  const std::vector<Blackboard>& blackboards,
                                  const std::vector<Adaptation>& runtime_adaptations);

 private:
  // plan() without the file position its errors are given.
  PlannedUtterance planAt(const murml::Utterance& u, speech::Utterance synthesized,
                          const std::vector<double>& phrase_pauses_s) const;
  // An arm's goal in a gesture: where its stroke starts (wrist and hand, W) and ends, and the
  // orientation task weights (hand frame) the target tracks it with.
  struct ArmGoal {
    model::Side side = model::Side::kRight;
    Eigen::Vector3d p_start_W = Eigen::Vector3d::Zero(), p_end_W = Eigen::Vector3d::Zero();
    Eigen::Quaterniond R_start_W = Eigen::Quaterniond::Identity();
    Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_entry_W = Eigen::Vector3d::Zero();  // the stroke's start velocity, m/s
  };
  // The arms a gesture moves (movements and keyframed arms; a mirrored arm is not listed).
  std::vector<ArmGoal> armGoals(const GestureForm& form) const;
  double preparationDuration(const GestureForm& form, bool from_previous,
                             const GestureForm* previous) const;
  double retractionDuration(const GestureForm& form) const;
  // The shortest stroke (s) the joints allow for a moving stroke at the forward model's fast
  // limits: its planned path (at the amplitude law's natural duration) time-scaled until a joint
  // meets them; negative where the stroke cannot go faster (a posture, keyframes, a stroke
  // already at the limits).
  double fastestStrokeDuration(const GestureForm& form) const;
  // The last resort before a late stroke: one-armed strokes moved nearer to where their
  // preparation starts (forms[c]: chunk c's gesture, null where it has none; moved in place),
  // with their preparations re-timed in timing_in and `timing` planned again.
  // nearer / nearer_adaptations: which chunks were moved nearer and how, kept across calls (a
  // re-timing calls it again on the moved forms; each is moved once).
  void placeNearerPostures(std::vector<ChunkTimingInput>& timing_in,
                           const std::vector<GestureForm*>& forms, const TimingConfig& tc,
                           TimingPlan& timing, std::vector<char>& nearer,
                           std::vector<Adaptation>& nearer_adaptations) const;

  model::RobotModel robot_;
  config::HardwareConfig hardware_;
  PlannerConfig config_;
  murml::TaskSpace task_space_;
  ForwardModel forward_;
  std::vector<double> rest_q_;
  std::unique_ptr<motor::MotorPlanner> motor_;
  ik::IkSolver ik_;         // preparation estimates: positions
  ik::IkSolver ik_held_;    // and the held orientation at them (no restarts)
  util::JobRunner runner_;  // the estimates of an utterance's gestures run side by side
};

}  // namespace coverbal::scheduler
