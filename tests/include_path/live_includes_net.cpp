// server/live may not include server/net: the arrow runs net -> api -> live.
#include "server/net/http_server.h"
