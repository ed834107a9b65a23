// server/run may not include server/live: the arrow runs live -> run.
#include "server/live/hub.h"
