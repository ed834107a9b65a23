// engine never includes db.
#include "db/store.h"
