// robot may include only engine/core, not db.
#include "db/store.h"
