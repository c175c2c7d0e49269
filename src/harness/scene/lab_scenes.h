// Small controlled scenes for tests and measurements: a fixed camera on a corner, with or
// without a moving object, so every change in the reference comes from the object.
#ifndef TSAO_HARNESS_LAB_SCENES_H
#define TSAO_HARNESS_LAB_SCENES_H

#include "harness/scene/scene.h"

namespace tsao::harness {

// A corner (floor, back wall, left wall) with a box against the wall, seen by a fixed camera.
Scene cornerScene();
// cornerScene with a ball (r 0.4 m) rolling along the back wall, 0.1 m from it, at 1.5 m/s.
Scene rollingBallScene();
// cornerScene with a crate in front of the back wall for frames 0-9, gone from frame 10 on.
Scene disocclusionScene();
// cornerScene with a ball (r 0.25 m) crossing the view 1.2 m in front of the camera at
// 1.7 m/s, in view from about frame 10 to 55: a mover close to the camera, far in front of
// the walls, whose taps touch most of the frame but whose occlusion reaches none of it.
Scene closePassScene();
// cornerScene seen by a still camera that cuts at frame kStillCutFrame to another still view:
// how fast each configuration converges after a cut, with no motion to lag behind (its
// convergence half-life must be a number for every configuration with history).
constexpr int kStillCutFrame = 24;
Scene stillCutScene();
// Thin occluders in front of a wall and on a floor, where horizon-based AO casts halos and loses
// occlusion: two rails on posts (4 cm, 0.3 m and 1 m from the wall), three poles (5 cm; 0.2, 0.6
// and 1.2 m from it), a stool on four 3.5 cm legs, a 2 cm plate hung 0.5 m from the wall, a
// 0.5 m deep shelf (real occlusion behind thin boards), and a 5 cm pole sweeping 1 m in front
// of the wall at 0.6 m/s; the camera dollies slowly sideways. No cuts.
Scene thinScene();

}  // namespace tsao::harness

#endif
