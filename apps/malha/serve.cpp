#include "apps/malha/serve.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <system_error>
#include <thread>

#include "malha/topology/error.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t stop_serving = 0;
extern "C" void on_serve_signal(int) { stop_serving = 1; }

bool send_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t sent = ::send(fd, data, size, MSG_NOSIGNAL);
    if (sent <= 0) return false;
    data += sent;
    size -= static_cast<std::size_t>(sent);
  }
  return true;
}

std::string content_type(const std::string& name) {
  if (name.size() > 5 && name.compare(name.size() - 5, 5, ".html") == 0) return "text/html; charset=utf-8";
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".js") == 0) return "text/javascript; charset=utf-8";
  return "application/octet-stream";
}

// A top-level name of plain characters: nothing that could reach outside the directory.
bool plain_name(const std::string& name) {
  if (name.empty() || name[0] == '.' || name.size() > 200) return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

struct Server {
  std::string dir, page;
  std::function<bool(const std::string&)> allowed;
  std::mutex log_mutex;
  std::atomic<int> open_connections{0};

  void log(const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex);
    std::cerr << line << "\n" << std::flush;
  }

  void answer(int fd) {
    std::string request;
    char buffer[4096];
    // The whole request within 10 s (each recv also times out): a client that trickles bytes
    // does not keep a thread.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (request.find("\r\n\r\n") == std::string::npos && request.size() < 16384) {
      if (std::chrono::steady_clock::now() > deadline) return;
      const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
      if (got <= 0) return;  // closed, or silent past the timeout
      request.append(buffer, static_cast<std::size_t>(got));
    }
    std::istringstream first(request.substr(0, request.find("\r\n")));
    std::string method, target, version;
    first >> method >> target >> version;
    std::string name = target.substr(0, target.find_first_of("?#"));
    if (name == "/") name = "/" + page;
    int code = 200;
    std::string body;
    if (method != "GET" && method != "HEAD") code = 405;
    else if (name.empty() || name[0] != '/' || !plain_name(name.substr(1)) || !allowed(name.substr(1))) code = 404;
    else {
      std::ifstream in(fs::path(dir) / name.substr(1), std::ios::binary);
      if (!in) code = 404;
      else body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const char* reason = code == 200 ? "OK" : code == 404 ? "Not Found" : "Method Not Allowed";
    if (code != 200) body = std::string(reason) + "\n";
    std::string head = "HTTP/1.1 " + std::to_string(code) + " " + reason + "\r\nContent-Type: " +
                       (code == 200 ? content_type(name) : std::string("text/plain; charset=utf-8")) +
                       "\r\nContent-Length: " + std::to_string(body.size()) +
                       // A view written again must not be mixed with chunks cached from before.
                       "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
    if (send_all(fd, head.data(), head.size()) && method != "HEAD") send_all(fd, body.data(), body.size());
    log((method == "GET" || method == "HEAD" ? method : std::string("(another method)")) + " " + (plain_name(name.substr(std::min<std::size_t>(1, name.size()))) ? name : "(a refused path)") +
        " " + std::to_string(code));
  }
};

}  // namespace

int serve_directory(const std::string& dir, const std::string& page, int port,
                    const std::function<bool(const std::string&)>& allowed) {
  const int listener = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener < 0) throw Error(std::string("--serve: cannot open a socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // this machine only
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || ::listen(listener, 64) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listener);
    throw Error("--port " + std::to_string(port) + ": cannot listen on 127.0.0.1: " + why);
  }
  socklen_t length = sizeof address;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
  auto server = std::make_shared<Server>();
  server->dir = dir;
  server->page = page;
  server->allowed = allowed;

  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = on_serve_signal;  // no SA_RESTART: poll() returns at a signal
  sigemptyset(&sa.sa_mask);
  stop_serving = 0;
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  std::cout << "http://127.0.0.1:" << ntohs(address.sin_port) << "/" << page << std::endl;
  server->log("serving " + dir + " until SIGINT (Ctrl-C) or SIGTERM");
  while (!stop_serving) {
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, 500) <= 0) continue;
    const int fd = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (server->open_connections >= 64) {  // a flood is dropped, not given threads
      ::close(fd);
      continue;
    }
    timeval timeout{10, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    ++server->open_connections;
    try {
      std::thread([server, fd] {
        server->answer(fd);
        ::close(fd);
        --server->open_connections;
      }).detach();
    } catch (const std::system_error&) {  // no thread to be had: this connection is dropped
      ::close(fd);
      --server->open_connections;
    }
  }
  ::close(listener);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  server->log("stopped serving");
  return 0;
}

}  // namespace malha::app
