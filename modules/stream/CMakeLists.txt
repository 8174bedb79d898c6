# One camera stream on domain types (reference.md 3.7): each frame's analysed
# people through the stream's tracker, their social cues over the track
# (zones, waving, attention), the latest description of every track and what
# FindPeople / DescribePerson ask of it; the registry of a server's streams.
# Nothing of the wire: server/ converts to and from the messages.
pmf_add_module(NAME stream
  SRCS src/observation.cc src/social_events.cc src/person_queries.cc src/stream.cc src/streams.cc
  DEPS pmf::pipeline pmf::tracking pmf::geometry pmf::social pmf::color pmf::core
  PRIVATE_DEPS absl::strings)
