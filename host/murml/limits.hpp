// Bounds on what a MURML or BML file may ask for, checked where it is read (file:line:col), so
// that no input makes `plan` or `perform` use unbounded memory, time or disk: `end="1e300"`
// once grew `plan` past 15 GB, and `end="1000000"` simulated a million seconds. Each bound is far
// beyond any gesture a person makes or utterance a study plays, and says where it comes from.
#pragma once

#include <cstddef>

namespace coverbal::murml::limits {

// Any time in a file (timing onset and end, BML sync times and offsets, keyframe times) and the
// planned utterance itself (s): 10 minutes, longer than any turn of a dialogue or study item.
inline constexpr double kMaxUtterance_s = 600.0;
// One gesture: its timing's span (end − onset) and a keyframe animation's span (s). Gesture
// strokes last a fraction of a second to a few seconds (McNeill); a minute is no gesture.
inline constexpr double kMaxGesture_s = 60.0;
// A movement's distance (cm): an arm reaches about 70 cm; 5 m is no movement of a hand.
inline constexpr double kMaxDistance_cm = 500.0;
// A point given as numbers (cm, body frame): pointTo targets may be far (ACE's files point at
// "1000 0 0", 10 m ahead), so 1 km.
inline constexpr double kMaxCoordinate_cm = 100000.0;
// Shapes of a curve (extent, roundness, skewedness): ACE's symbols lie in [-1, 1] and extents in
// tens of cm; their magnitude is bounded as a distance is.
inline constexpr double kMaxShapeValue = kMaxDistance_cm;
// Speech: 10 minutes at espeak-ng's fastest rate (450 words per minute).
inline constexpr std::size_t kMaxWords = 4500;
// Per utterance: gestures (one per second of the longest utterance) and keyframes per keyframing
// (100 per second of the longest gesture).
inline constexpr std::size_t kMaxGestures = 600;
inline constexpr std::size_t kMaxKeyframes = 6000;
// Utterances in one file (the file's size is bounded by ParseOptions::max_bytes, 4 MiB).
inline constexpr std::size_t kMaxUtterances = 1000;

}  // namespace coverbal::murml::limits
