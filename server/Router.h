// The routing API in one include, for the session and the tests: routes as pure functions of a
// request, testable without sockets or GL. Each idea has its own header.
#pragma once

#include "CachedRenders.h" // renders answered from, and kept in, the response cache
#include "Cors.h"          // which pages may read the answers
#include "Negotiation.h"   // Accept and the representations
#include "RenderAnswer.h"  // the answer to a finished render
#include "RenderRequest.h" // a render for the pool
#include "RequestId.h"     // X-Request-Id
#include "Responses.h"     // the shapes of an answer, problem+json included
#include "Routes.h"        // the route table
#include "ServerConfig.h"  // the configuration
#include "Services.h"      // what a route may use
