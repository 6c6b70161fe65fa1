#pragma once
// For the tests that talk DDS or start mmh processes: DDS on the loopback interface, a child
// process, and plain Cyclone DDS writers and readers (written here, not mmh's own plumbing).
#include <dds/dds.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace mmh::test {

/// DDS on the loopback interface with unicast discovery (no multicast needed), for this process
/// and the processes it starts; a domain of this process's own, so parallel tests do not meet.
inline int ddsOnLoopback() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General><Discovery><Peers><Peer "
         "address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto</ParticipantIndex>"
         "</Discovery></Domain></CycloneDDS>",
         1);
  return 100 + static_cast<int>(getpid() % 100);
}

/// A child process, its output in `log`.
struct Process {
  pid_t pid = -1;
  Process(const std::vector<std::string>& argv, const std::string& log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  Process(Process&& o) noexcept : pid(o.pid) { o.pid = -1; }
  Process(const Process&) = delete;
  /// Waits for the exit; its code (-1 when killed by a signal).
  int wait() {
    if (pid <= 0) return -1;
    int status = 0;
    waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  /// The exit code after `sig` (-1 when killed by a signal).
  int stop(int sig) {
    if (pid <= 0) return -1;
    kill(pid, sig);
    return wait();
  }
  ~Process() { stop(SIGKILL); }
};

/// A participant with plain readers and writers of ROS 2's types.
struct DdsPeer {
  dds_entity_t participant;
  explicit DdsPeer(int domain)
      : participant(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr)) {
  }
  ~DdsPeer() { dds_delete(participant); }
  DdsPeer(const DdsPeer&) = delete;
  DdsPeer& operator=(const DdsPeer&) = delete;
  dds_entity_t topic(const char* name, const dds_topic_descriptor_t* type) {
    return dds_create_topic(participant, type, name, nullptr, nullptr);
  }
  /// Reliable or best effort, keep last 10.
  static dds_qos_t* qos(bool reliable) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    return q;
  }
  dds_entity_t writer(const char* name, const dds_topic_descriptor_t* type) {
    dds_qos_t* q = qos(true);
    const dds_entity_t w = dds_create_writer(participant, topic(name, type), q, nullptr);
    dds_delete_qos(q);
    return w;
  }
  dds_entity_t reader(const char* name, const dds_topic_descriptor_t* type, bool reliable = true) {
    dds_qos_t* q = qos(reliable);
    const dds_entity_t r = dds_create_reader(participant, topic(name, type), q, nullptr);
    dds_delete_qos(q);
    return r;
  }
};

/// Whether the writer matched a reader within 10 s.
inline bool matched(dds_entity_t writer) {
  for (int i = 0; i < 2000; ++i) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) >= 0 && st.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

/// Takes one sample into *out, trying `tries` times 10 ms apart (10 s by default).
template <typename T>
bool takeOne(dds_entity_t reader, T* out, int tries = 1000) {
  for (int i = 0; i < tries; ++i) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info[1];
    const int n = dds_take(reader, samples, info, 1, 1);
    if (n > 0 && info[0].valid_data) {
      // Shallow: the loan is not returned, so its strings and sequences stay valid until the
      // reader is deleted.
      *out = *static_cast<T*>(samples[0]);
      return true;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace mmh::test
