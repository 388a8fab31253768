#include "Ties.h"

namespace trompe::reference {

constinit thread_local bool tieSeen = false;

} // namespace trompe::reference
