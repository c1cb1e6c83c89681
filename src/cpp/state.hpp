// What every march leaves behind, shared by all schemes and by Python: the point states
// (geodesia.State), the stop reasons (Front.stop) and the counters of a march (the info
// dict of the bindings).
#pragma once

#include <cstdint>

namespace geodesia {

// Point states, as geodesia.State.
enum : uint8_t {
    kFar = 0,       // never touched
    kTrial = 1,     // has a tentative value (in the queue)
    kAccepted = 2,  // final value
    kWall = 3,      // outside the domain: mask, infinite cost, wall face or padding
};

// Why a march stopped (bindings_common.hpp names them for Python).
enum Stop : int {
    kComplete = 0,     // every reachable point is accepted (or the sweeps converged)
    kTargets = 1,      // every target is accepted
    kMaxDistance = 2,  // the front passed max_distance
    kMaxSweeps = 3,    // the iterative scheme ran out of sweeps
};

struct MarchInfo {
    int64_t accepted = 0;    // points with a final value
    int64_t sweeps = 0;      // iterative scheme: sweeps done
    int64_t queue_peak = 0;  // fast marching: the largest queue
    double residual = 0.0;   // iterative scheme: the largest relative change of the last sweep
    int stop = kComplete;
};

}  // namespace geodesia
