// An object's velocity from one see entry (Appendix E, equations E.8 and E.9): the server
// reports dist_chg and dir_chg of the velocity relative to the observer, so
//   v_x = distChng * e_x - dirChng * (pi/180) * distance * e_y
//   v_y = distChng * e_y + dirChng * (pi/180) * distance * e_x
// where e is the unit vector from the observer to the object. In server coordinates the
// server's own formulas have this form, so no convention changes are needed.
#ifndef MURAL_AGENT_WORLD_VELOCITY_H_
#define MURAL_AGENT_WORLD_VELOCITY_H_

#include "Eigen/Core"

namespace mural::agent {

// `global_direction` is the object's direction from the observer in global terms
// (observer gaze + reported direction), radians. Returns the velocity relative to the
// observer; add the observer's own velocity for the global one.
Eigen::Vector2d RelativeVelocity(double distance, double global_direction, double dist_chg,
                                 double dir_chg_deg);

}  // namespace mural::agent

#endif  // MURAL_AGENT_WORLD_VELOCITY_H_
