#pragma once

#include "absl/status/statusor.h"
#include "orchard/v1/job.pb.h"
#include "orchard/v1/orchard.pb.h"
#include "orchard/v1/query.pb.h"
#include "orchard/v1/session.pb.h"
#include "orchard/v1/token.pb.h"
#include "orchard/v1/upload.pb.h"
#include "server/store/records.h"

namespace orchard::api {

// Store records -> API messages.
v1::Orchard ToProto(const store::OrchardRecord& o);
v1::Upload ToProto(const store::UploadRecord& u);
v1::Session ToProto(const store::SessionRecord& s);
v1::Job ToProto(const store::JobRecord& j);
v1::Fruit ToProto(const store::FruitRecord& f);
v1::Token ToProto(const store::TokenRecord& t);
v1::Tree ToProto(const store::TreeRecord& t);
v1::SessionState ToProto(store::SessionState s);
v1::JobState ToProto(store::JobState s);
v1::JobKind ToProto(store::JobKind k);
store::JobState FromProto(v1::JobState s);

}  // namespace orchard::api
