#pragma once

#include <string>

#include "client/cli/client_context.h"
#include "orchard/v1/job.pb.h"

namespace orchard::cli {

// Follows JobService.WatchJob until the job reaches a terminal state and
// returns it. Progress lines go to stderr unless `quiet`. A stream broken by
// the transport is re-opened a few times with backoff (the job lives on in
// the server); other errors throw CliError.
orchard::v1::Job WatchJobToEnd(const ClientContext& context, const std::string& job_id, bool quiet);

// Exit status for a finished job, printing the one-line error for a job that
// did not succeed, or the warnings of its result (one line each, on stderr)
// for one that did: 0 when it succeeded, 1 otherwise.
int ReportJobOutcome(const orchard::v1::Job& job);

}  // namespace orchard::cli
