#pragma once
// A file of server/run that includes a header of server/live: the arrow
// check must reject it (tests/server/CMakeLists.txt).
#include "server/live/hub.h"
