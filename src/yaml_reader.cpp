// Reading input files within limits: regular files of bounded size, YAML documents of bounded
// depth and expanded size, one document per file. See yaml_reader.hpp.
#include "yaml_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

namespace formation::sim {

namespace {

std::string sizeText(std::uintmax_t bytes) { return std::to_string(bytes) + " bytes"; }

/// Closes a file descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readInputFile(const std::string& path, const std::string& what,
                          const std::function<void(const std::string&)>& fail) {
  return readInputFile(path, what, InputLimits::max_file_bytes, "4 MiB", fail);
}

std::string readInputFile(const std::string& path, const std::string& what,
                          std::uintmax_t max_bytes, const std::string& limit_name,
                          const std::function<void(const std::string&)>& fail) {
  const std::string limit = "the limit of " + sizeText(max_bytes) + " (" + limit_name + ")";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) fail("cannot open the " + what + ": no such file");
    fail("cannot open the " + what + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) fail("the " + what + " is a directory, not a file");
  // A FIFO would block until a writer comes (or stream for ever), a device such as /dev/zero
  // never ends: only regular files are read. Checked before opening, since opening a FIFO blocks.
  if (!S_ISREG(st.st_mode))
    fail("the " + what + " is not a regular file (a FIFO, device or socket): refused");
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    fail("the " + what + " is " + sizeText(static_cast<std::uintmax_t>(st.st_size)) + ", above " +
         limit);
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (f.fd < 0) {
    if (errno == EACCES) fail("cannot open the " + what + ": permission denied or unreadable");
    fail("cannot open the " + what + ": " + std::strerror(errno));
  }
  // The path may have been swapped between stat and open: check what was opened.
  if (::fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode))
    fail("the " + what + " is not a regular file (a FIFO, device or socket): refused");
  std::string text;
  // (the opened file's size, within the limit: it may not be the file stat() saw)
  text.reserve(
      static_cast<std::size_t>(std::min(static_cast<std::uintmax_t>(st.st_size), max_bytes)));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot read the " + what + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > max_bytes)  // a file that grows while it is read
      fail("the " + what + " is more than " + sizeText(max_bytes) + ", above " + limit);
  }
  return text;
}

namespace {

/// One pass over the parser's events, before any node is built: depth, expanded size, cycles.
class LimitsHandler : public YAML::EventHandler {
 public:
  LimitsHandler(const std::string& file, std::size_t& total) : file_(file), total_(total) {}

  void OnDocumentStart(const YAML::Mark& m) override { start_ = m; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    if (events_ == 0) null_at_ = m;
    leaf(m, anchor, true);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    const auto it = sizes_.find(anchor);
    if (it == sizes_.end())  // yaml-cpp resolves an alias to an enclosing anchor into a cycle
      fail(m,
           "YAML alias: refers to a node that contains it (a cycle); aliases must refer to a "
           "finished node");
    add(m, it->second);
    ++events_;
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(m, anchor, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(m, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(m, anchor);
  }
  void OnMapEnd() override { close(); }

  /// True when the document was one bare null (an empty document).
  bool empty() const { return events_ == 1 && only_null_; }
  const YAML::Mark& nullMark() const { return null_at_; }
  const YAML::Mark& start() const { return start_; }
  std::size_t events() const { return events_; }
  const YAML::Mark& firstContent() const { return first_; }

 private:
  struct Frame {
    YAML::anchor_t anchor;
    std::size_t size;  // expanded nodes so far, itself included
  };
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& what) const {
    throw InputError(file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, what);
  }
  void add(const YAML::Mark& m, std::size_t n) {
    if (n > InputLimits::max_nodes || total_ > InputLimits::max_nodes - n)
      fail(m, "YAML: more than " + std::to_string(InputLimits::max_nodes) +
                  " nodes with every alias expanded, above the limit (nested aliases, 'billion "
                  "laughs'?)");
    total_ += n;
    if (!stack_.empty()) stack_.back().size += n;
  }
  void leaf(const YAML::Mark& m, YAML::anchor_t anchor, bool is_null) {
    if (events_ == 0) first_ = m;
    only_null_ = only_null_ && is_null;
    ++events_;
    add(m, 1);
    if (anchor) sizes_[anchor] = 1;
  }
  void open(const YAML::Mark& m, YAML::anchor_t anchor) {
    if (events_ == 0) first_ = m;
    only_null_ = false;
    ++events_;
    if (static_cast<int>(stack_.size()) >= InputLimits::max_depth)
      fail(m, "YAML: lists and mappings nested more than " +
                  std::to_string(InputLimits::max_depth) + " deep, above the limit");
    add(m, 1);
    stack_.push_back({anchor, 1});
  }
  void close() {
    const Frame f = stack_.back();
    stack_.pop_back();
    if (f.anchor) sizes_[f.anchor] = f.size;
    if (!stack_.empty()) stack_.back().size += f.size - 1;  // its own node was added at open
  }

  const std::string& file_;
  std::size_t& total_;
  std::vector<Frame> stack_;
  std::map<YAML::anchor_t, std::size_t> sizes_;
  std::size_t events_ = 0;
  bool only_null_ = true;
  YAML::Mark start_ = YAML::Mark::null_mark(), null_at_ = YAML::Mark::null_mark(),
             first_ = YAML::Mark::null_mark();
};

}  // namespace

YAML::Node parseYamlDocument(const std::string& text, const std::string& file,
                             const std::string& document) {
  auto syntax = [&](const YAML::Exception& e) {
    return InputError(file, e.mark.line >= 0 ? e.mark.line + 1 : 1,
                      e.mark.column >= 0 ? e.mark.column + 1 : 1, "YAML syntax: " + e.msg);
  };
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    std::size_t total = 0;
    long last_null_pos = -1;
    for (std::size_t doc = 0;; ++doc) {
      LimitsHandler h(file, total);
      if (!parser.HandleNextDocument(h)) break;
      if (h.empty()) {
        // yaml-cpp 0.7 stalls on a token it cannot start a document with (a lone ','): it
        // returns the same empty document for ever (LoadAll then grows without bound).
        if (h.nullMark().pos == last_null_pos) {
          const auto at = static_cast<std::size_t>(h.nullMark().pos);
          const std::string token =
              at < text.size() ? std::string(1, text[at]) : std::string("end of file");
          throw InputError(file, h.nullMark().line + 1, h.nullMark().column + 1,
                           "YAML syntax: unexpected '" + token + "' (not the start of a value)");
        }
        last_null_pos = h.nullMark().pos;
      } else {
        last_null_pos = -1;
        if (doc >= 1) {
          const YAML::Mark m = h.firstContent();
          throw InputError(file, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1,
                           "a second YAML document; " + document + " holds exactly one");
        }
      }
      if (doc + 1 >= InputLimits::max_documents)
        throw InputError(file, h.start().line + 1, h.start().column + 1,
                         "YAML: more than " + std::to_string(InputLimits::max_documents) +
                             " documents, above the limit");
    }
    return YAML::Load(text);  // the first document; within the limits just checked
  } catch (const YAML::ParserException& e) {
    throw syntax(e);
  } catch (const YAML::Exception& e) {
    throw syntax(e);
  }
}

namespace {
bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

/// Whether `part` is a list index (an integer >= 0), into `i`.
bool isIndex(const std::string& part, std::size_t& i) {
  long v = 0;
  if (!parseLong(part, v) || v < 0) return false;
  i = static_cast<std::size_t>(v);
  return true;
}
}  // namespace

std::string setDotted(YAML::Node root, const std::string& key, const YAML::Node& value) {
  return editDotted(root, key, &value, false);
}

std::string editDotted(YAML::Node root, const std::string& key, const YAML::Node* value,
                       bool lists) {
  const std::vector<std::string> parts = splitAt(key, '.');
  YAML::Node cur;
  cur.reset(root);
  std::string path;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    const std::string& part = parts[k];
    path += (k ? "." : "") + part;
    std::size_t i = 0;
    YAML::Node next;
    if (lists && cur.IsSequence()) {
      if (!isIndex(part, i) || i >= cur.size())
        return "'" + path + "': '" + path.substr(0, path.size() - part.size()) + "' is a list of " +
               std::to_string(cur.size()) + " items; use an index from 0";
      next.reset(cur[i]);
    } else {
      const YAML::Node& ccur = cur;  // const access: looking never inserts keys
      const YAML::Node child = ccur[part];
      if (!child || child.IsNull()) {
        if (!value) return "";
        cur[part] = YAML::Node(YAML::NodeType::Map);
      } else if (lists && !child.IsMap() && !child.IsSequence()) {
        return "'" + path + "' is a single value in the scenario, so '" + key + "' cannot be set";
      } else if (!lists && !child.IsMap()) {
        return "'" + path + "' is " + (child.IsSequence() ? "a list" : "a single value") +
               " in the scenario, not a mapping, so '" + key + "' cannot be set";
      }
      next.reset(cur[part]);
    }
    cur.reset(next);
  }
  std::size_t i = 0;
  if (lists && cur.IsSequence()) {
    if (!isIndex(parts.back(), i) || i >= cur.size())
      return "'" + key + "': a list of " + std::to_string(cur.size()) +
             " items; use an index from 0";
    if (value)
      cur[i] = *value;
    else
      cur.remove(i);
  } else if (value) {
    cur[parts.back()] = *value;
  } else {
    cur.remove(parts.back());
  }
  return "";
}

YAML::Node findDotted(const YAML::Node& root, const std::string& key) {
  YAML::Node cur;
  cur.reset(root);
  for (const auto& part : splitAt(key, '.')) {
    const YAML::Node& ccur = cur;  // const access: reading never inserts keys
    std::size_t i = 0;
    if (ccur.IsSequence() && isIndex(part, i)) {
      if (i >= ccur.size()) return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(ccur[i]);
    } else if (ccur.IsMap() && ccur[part]) {
      cur.reset(ccur[part]);
    } else {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return cur;
}

bool isKeyError(const std::string& message, const std::string& key) {
  const std::string lead = "unknown key '";
  if (!startsWith(message, lead)) return false;
  const std::size_t end = message.find('\'', lead.size());
  if (end == std::string::npos) return false;
  const std::string named = message.substr(lead.size(), end - lead.size());
  return key == named || startsWith(key, named + ".");
}

}  // namespace formation::sim
