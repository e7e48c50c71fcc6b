// The MPI path of the study runner (optional: compiled with CDPR_WITH_MPI when CMake finds
// MPI). Rank 0 is the master: it holds the journal, hands out run ids one at a time on request
// and runs some itself; every other rank is a worker that runs ids with its OpenMP threads.
//
// Protocol (MPI_COMM_WORLD, small point-to-point messages, all ranks' main threads only):
//   worker -> 0  kHello   "<spec hash> <threads>"       once, first
//   worker -> 0  kRequest (empty)                       threads + 1 times at start (prefetch)
//   0 -> worker  kWork    one long long: a run id, or -1 = no more work; one per request/result
//   worker -> 0  kResult  the run's journal record (JSON text); also asks for the next id
//   worker -> 0  kDone    (empty) after the last reply arrived and the last result was sent
// So a run costs two messages: its id out, its record back. A worker holds at most threads + 1
// ids; when one dies, mpirun's default MPI_ERRORS_ARE_FATAL ends the job, the journal keeps
// what finished and a rerun resumes.
#include <cstdio>
#include <cstdlib>

#include "cdpr/studies/study.hpp"
#include "study_internal.hpp"

#ifdef CDPR_WITH_MPI
#include <mpi.h>
#include <omp.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

// Open MPI's handle macros are C casts.
#pragma GCC diagnostic ignored "-Wold-style-cast"
#endif

namespace cdpr::study {

namespace {
MpiInfo g_mpi;
}

const MpiInfo& mpi_info() { return g_mpi; }

#ifdef CDPR_WITH_MPI

bool mpi_built() { return true; }

MpiInfo mpi_begin() {
  // Only under a launcher: a plain `cdpr study` never initialises MPI (no singleton start-up).
  bool launched = false;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"})
    launched = launched || std::getenv(v) != nullptr;
  if (!launched || g_mpi.active) return g_mpi;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    std::fprintf(stderr, "cdpr: error: the MPI library does not provide MPI_THREAD_FUNNELED\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  g_mpi.active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_mpi.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_mpi.size);
  return g_mpi;
}

void mpi_end() {
  if (g_mpi.active) MPI_Finalize();
  g_mpi.active = false;
}

void mpi_abort(int code) {
  std::fflush(stderr);
  if (g_mpi.active) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

namespace detail {
namespace {

enum Tag : int { kHello = 1, kRequest = 2, kWork = 3, kResult = 4, kDone = 5 };

void pause_briefly() { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "\ncdpr: error (MPI rank %d of %d): %s\n", g_mpi.rank, g_mpi.size,
               what.c_str());
  mpi_abort(1);
}

void send_text(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string recv_text(const MPI_Status& st) {
  int len = 0;
  MPI_Get_count(&st, MPI_CHAR, &len);
  std::string buf(static_cast<std::size_t>(len), '\0');
  MPI_Recv(buf.data(), len, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return buf;
}

}  // namespace

std::size_t mpi_master(const Spec& spec, const std::vector<std::size_t>& pending,
                       const std::set<std::size_t>& logged, const std::string& out_dir, int threads,
                       Journal& journal, const ProgressFn& progress, int* threads_total) {
  std::mutex mu;  // guards next, outstanding, done, the journal
  std::size_t next = 0, done = 0;
  std::map<std::size_t, int> outstanding;  // run id -> worker rank holding it
  int total = threads;
  const auto journal_record = [&](const nlohmann::json& rec, bool sync) {
    // A run whose outputs did not reach the disk is not journaled; the job ends (a rerun
    // resumes and redoes it), as for any other failure of a rank.
    if (io_failed(rec)) {
      try {
        journal.sync();
      } catch (const std::exception&) {
      }
      fail(io_failure_message(rec));
    }
    // A run cancelled by a signal on rank 0 is redone by the resume, never journaled.
    if (rec.value("status", std::string()) == kCancelled) return;
    try {
      journal.append(rec, sync);
    } catch (const std::exception& e) {
      fail(e.what());
    }
    ++done;
    progress(done);
  };

#pragma omp parallel num_threads(threads + 1)
  {
    if (omp_get_thread_num() == 0) {  // the main thread: all MPI calls of rank 0
      int workers_done = 0;
      std::vector<std::pair<int, long long>> replies;  // (rank, run id or -1)
      while (workers_done < g_mpi.size - 1) {
        // Drain what has arrived, journal the records with one fsync for the batch (group
        // commit), then answer: a worker holds one id in reserve, so it never waits for this.
        replies.clear();
        bool appended = false;
        for (int batch = 0; batch < 4096; ++batch) {
          int flag = 0;
          MPI_Status st;
          MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
          if (!flag) break;
          const std::string msg = recv_text(st);
          const int src = st.MPI_SOURCE;
          if (st.MPI_TAG == kHello) {
            std::istringstream in(msg);
            std::string hash;
            int t = 0;
            in >> hash >> t;
            if (hash != spec.hash)
              fail("rank " + std::to_string(src) + " loaded another version of " + spec.file +
                   " (spec hash " + hash + ", rank 0 has " + spec.hash +
                   "); every rank must read the same spec");
            total += t;
            continue;
          }
          if (st.MPI_TAG == kDone) {
            ++workers_done;
            continue;
          }
          std::lock_guard<std::mutex> lock(mu);
          if (st.MPI_TAG == kResult) {
            const nlohmann::json rec = nlohmann::json::parse(msg, nullptr, false);
            if (rec.is_discarded() || !rec.contains("run_id"))
              fail("rank " + std::to_string(src) + " sent a malformed record");
            const std::size_t id = rec["run_id"].get<std::size_t>();
            const auto it = outstanding.find(id);
            if (it == outstanding.end() || it->second != src)
              fail("rank " + std::to_string(src) + " sent run " + std::to_string(id) +
                   ", which it was not given");
            outstanding.erase(it);
            journal_record(rec, false);
            appended = true;
          } else if (st.MPI_TAG != kRequest) {
            fail("unexpected message tag " + std::to_string(st.MPI_TAG) + " from rank " +
                 std::to_string(src));
          }
          long long reply = -1;
          if (next < pending.size()) {
            reply = static_cast<long long>(pending[next]);
            outstanding[pending[next++]] = src;
          }
          replies.emplace_back(src, reply);
        }
        if (appended) {
          std::lock_guard<std::mutex> lock(mu);
          try {
            journal.sync();
          } catch (const std::exception& e) {
            fail(e.what());
          }
        }
        for (const auto& [dest, reply] : replies)
          MPI_Send(&reply, 1, MPI_LONG_LONG, dest, kWork, MPI_COMM_WORLD);
        if (replies.empty() && workers_done < g_mpi.size - 1) pause_briefly();
      }
    } else {  // compute threads of rank 0 take ids from the same queue
      while (true) {
        std::size_t id = 0;
        {
          std::lock_guard<std::mutex> lock(mu);
          if (next >= pending.size()) break;
          id = pending[next++];
        }
        const nlohmann::json rec = execute_run(spec, spec.runs[id], logged.count(id) > 0, out_dir);
        std::lock_guard<std::mutex> lock(mu);
        journal_record(rec, true);
      }
    }
  }
  if (!outstanding.empty())
    fail("run " + std::to_string(outstanding.begin()->first) + " given to rank " +
         std::to_string(outstanding.begin()->second) + " never came back");
  if (threads_total) *threads_total = total;
  return done;
}

void mpi_worker(const Spec& spec, const std::set<std::size_t>& logged, const std::string& out_dir,
                int threads) {
  // Test hook: a worker that dies on its first reply (the CTest resume-after-death case).
  const char* die = std::getenv("CDPR_STUDY_TEST_KILL_RANK");
  const bool must_die = die && std::atoi(die) == g_mpi.rank;

  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::size_t> inbox;   // ids received, not started
  std::deque<std::string> outbox;  // records finished, not sent
  bool no_more = false;
  int busy = 0;

#pragma omp parallel num_threads(threads + 1)
  {
    if (omp_get_thread_num() == 0) {  // the main thread: all MPI calls of this rank
      send_text(spec.hash + " " + std::to_string(threads), 0, kHello);
      int awaiting = 0;  // requests (or results) not yet answered
      for (int i = 0; i < threads + 1; ++i, ++awaiting)
        MPI_Send(nullptr, 0, MPI_CHAR, 0, kRequest, MPI_COMM_WORLD);
      while (true) {
        std::deque<std::string> to_send;
        {
          std::lock_guard<std::mutex> lock(mu);
          to_send.swap(outbox);
        }
        for (const std::string& rec : to_send) {
          send_text(rec, 0, kResult);
          ++awaiting;
        }
        bool got = false;
        while (awaiting > 0) {
          int flag = 0;
          MPI_Iprobe(0, kWork, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
          if (!flag) break;
          long long id = -1;
          MPI_Recv(&id, 1, MPI_LONG_LONG, 0, kWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          if (must_die) std::raise(SIGKILL);
          --awaiting;
          got = true;
          std::lock_guard<std::mutex> lock(mu);
          if (id < 0)
            no_more = true;
          else
            inbox.push_back(static_cast<std::size_t>(id));
        }
        if (got) cv.notify_all();
        {
          std::lock_guard<std::mutex> lock(mu);
          if (no_more && inbox.empty() && busy == 0 && outbox.empty() && awaiting == 0) break;
        }
        if (to_send.empty() && !got) pause_briefly();
      }
      MPI_Send(nullptr, 0, MPI_CHAR, 0, kDone, MPI_COMM_WORLD);
    } else {
      while (true) {
        std::size_t id = 0;
        {
          std::unique_lock<std::mutex> lock(mu);
          cv.wait(lock, [&] { return !inbox.empty() || no_more; });
          if (inbox.empty()) break;
          id = inbox.front();
          inbox.pop_front();
          ++busy;
        }
        const std::string rec =
            execute_run(spec, spec.runs[id], logged.count(id) > 0, out_dir).dump();
        std::lock_guard<std::mutex> lock(mu);
        outbox.push_back(rec);
        --busy;
      }
    }
  }
}

}  // namespace detail

#else  // no MPI in this build

bool mpi_built() { return false; }
MpiInfo mpi_begin() { return g_mpi; }
void mpi_end() {}
void mpi_abort(int code) { std::exit(code); }

namespace detail {
std::size_t mpi_master(const Spec&, const std::vector<std::size_t>&, const std::set<std::size_t>&,
                       const std::string&, int, Journal&, const ProgressFn&, int*) {
  throw std::runtime_error("this cdpr was built without MPI");
}
void mpi_worker(const Spec&, const std::set<std::size_t>&, const std::string&, int) {
  throw std::runtime_error("this cdpr was built without MPI");
}
}  // namespace detail

#endif

}  // namespace cdpr::study
