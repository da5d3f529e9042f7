//! Headless Chromium driven over the Chrome DevTools Protocol (CDP), for the
//! gallery's browser test and the README's screenshot.
//!
//! Chromium is started with `--remote-debugging-port=0`; the WebSocket address it
//! prints on stderr is where the protocol's JSON messages go (through `tungstenite`,
//! on a plain loopback socket). One page target is attached in flattened session
//! mode; `Runtime`, `Log` and `Page` events are kept, so that every console error,
//! uncaught exception and failed resource load since the page was opened can be
//! reported. The flags are those that run Debian's Chromium as root in a closed
//! network (no sandbox, no GPU, no background networking), with a fresh profile
//! folder removed afterwards.

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{Value, json};
use tungstenite::{Message, WebSocket};

/// The environment variable that names the Chromium executable, overriding the search.
pub const CHROMIUM_ENV: &str = "CHROMIUM";

/// The Chromium (or Chrome) executable: `$CHROMIUM`, else the first of `chromium`,
/// `chromium-browser`, `google-chrome`, `google-chrome-stable` on `PATH`.
#[must_use]
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(CHROMIUM_ENV) {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|p| p.is_file())
}

/// A `file://` URL of an absolute path.
#[must_use]
pub fn file_url(path: &Path) -> String {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut url = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => url.push(b as char),
            _ => url.push_str(&format!("%{b:02X}")),
        }
    }
    url
}

/// What a screenshot shows.
#[derive(Clone, Copy, Debug)]
pub enum Shot<'a> {
    /// What the viewport shows now (fixed overlays included).
    Viewport,
    /// The whole page, beyond the viewport.
    FullPage,
    /// The page from its top through the bottom of the first element `selector` matches.
    Through(&'a str),
}

/// A running headless Chromium with one attached page.
pub struct Browser {
    child: Child,
    socket: WebSocket<TcpStream>,
    profile: PathBuf,
    session: String,
    next_id: u64,
    events: Vec<Value>,
    stderr: Arc<Mutex<Vec<String>>>,
}

const TIMEOUT: Duration = Duration::from_secs(60);

impl Browser {
    /// Starts `exe` headless with a `width` × `height` viewport and attaches to a blank page.
    ///
    /// # Errors
    /// When Chromium does not start, does not offer the protocol, or the page cannot be attached.
    pub fn launch(exe: &Path, width: u32, height: u32) -> Result<Self, String> {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let profile = std::env::temp_dir().join(format!("rt-gallery-chromium-{}-{nanos}", std::process::id()));
        let _ = std::fs::remove_dir_all(&profile);
        std::fs::create_dir_all(&profile).map_err(|e| format!("{}: {e}", profile.display()))?;
        let mut child = Command::new(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--disable-dev-shm-usage",
                "--hide-scrollbars",
                "--mute-audio",
                "--remote-debugging-port=0",
                "--remote-allow-origins=*",
                &format!("--window-size={width},{height}"),
                &format!("--user-data-dir={}", profile.display()),
                "about:blank",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
        let stderr = Arc::new(Mutex::new(Vec::new()));
        let (tx, rx) = mpsc::channel();
        if let Some(pipe) = child.stderr.take() {
            let lines = Arc::clone(&stderr);
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    if let Some(at) = line.find("ws://") {
                        let _ = tx.send(line[at..].trim().to_string());
                    }
                    if let Ok(mut l) = lines.lock() {
                        l.push(line);
                    }
                }
            });
        }
        let fail = |child: &mut Child, stderr: &Arc<Mutex<Vec<String>>>, what: String| {
            let _ = child.kill();
            let _ = child.wait();
            let tail = stderr.lock().map(|l| l.iter().rev().take(15).rev().cloned().collect::<Vec<_>>().join("\n"));
            format!("{what}; Chromium's stderr:\n{}", tail.unwrap_or_default())
        };
        let url = match rx.recv_timeout(Duration::from_secs(30)) {
            Ok(u) => u,
            Err(_) => {
                return Err(fail(&mut child, &stderr, "Chromium did not offer the DevTools protocol in 30 s".into()));
            }
        };
        let socket = match connect(&url) {
            Ok(s) => s,
            Err(e) => return Err(fail(&mut child, &stderr, e)),
        };
        let mut browser =
            Browser { child, socket, profile, session: String::new(), next_id: 0, events: Vec::new(), stderr };
        let target = browser.call(None, "Target.createTarget", json!({ "url": "about:blank" }))?;
        let target_id = target["targetId"].as_str().ok_or("Target.createTarget gave no targetId")?.to_string();
        let attached =
            browser.call(None, "Target.attachToTarget", json!({ "targetId": target_id, "flatten": true }))?;
        browser.session = attached["sessionId"].as_str().ok_or("Target.attachToTarget gave no sessionId")?.to_string();
        for method in ["Page.enable", "Runtime.enable", "Log.enable"] {
            browser.page_call(method, json!({}))?;
        }
        browser.page_call(
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": width, "height": height, "deviceScaleFactor": 1, "mobile": false }),
        )?;
        Ok(browser)
    }

    fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Result<Value, String> {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = session {
            msg["sessionId"] = json!(s);
        }
        self.socket.send(Message::text(msg.to_string())).map_err(|e| format!("{method}: {e}"))?;
        let deadline = Instant::now() + TIMEOUT;
        loop {
            let v = self.next_message(deadline).map_err(|e| format!("{method}: {e}"))?;
            if v["id"].as_u64() == Some(id) {
                if let Some(err) = v.get("error") {
                    return Err(format!("{method}: {err}"));
                }
                return Ok(v["result"].clone());
            }
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
    }

    /// Calls `method` on the attached page.
    ///
    /// # Errors
    /// The protocol's error, or a timeout.
    pub fn page_call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        let session = self.session.clone();
        self.call(Some(&session), method, params)
    }

    fn next_message(&mut self, deadline: Instant) -> Result<Value, String> {
        loop {
            if Instant::now() > deadline {
                return Err("no answer from Chromium within 60 s".into());
            }
            match self.socket.read() {
                Ok(Message::Text(t)) => return serde_json::from_str(t.as_str()).map_err(|e| e.to_string()),
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                Err(e) => return Err(e.to_string()),
            }
        }
    }

    /// Opens `url` in the page and waits for its load event and for every image to
    /// finish loading (or failing).
    ///
    /// # Errors
    /// When navigation fails or the page does not load in time.
    pub fn open(&mut self, url: &str) -> Result<(), String> {
        let seen = self.events.len();
        let nav = self.page_call("Page.navigate", json!({ "url": url }))?;
        if let Some(e) = nav.get("errorText").and_then(Value::as_str) {
            return Err(format!("cannot open {url}: {e}"));
        }
        let deadline = Instant::now() + TIMEOUT;
        while !self.events[seen..].iter().any(|e| e["method"] == "Page.loadEventFired") {
            let v = self.next_message(deadline)?;
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
        // The blank page's own load event may be the one seen: wait for this page.
        while self.eval("document.readyState === 'complete' && location.protocol !== 'about:'")? != json!(true) {
            if Instant::now() > deadline {
                return Err(format!("{url} did not finish loading within 60 s"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        self.eval(
            "Promise.all([...document.images].map(i => i.complete ? 0 : new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); }))).then(() => true)",
        )?;
        Ok(())
    }

    /// Evaluates a JavaScript expression in the page (awaiting a promise) and returns
    /// its value as JSON.
    ///
    /// # Errors
    /// A JavaScript exception, or a protocol error.
    pub fn eval(&mut self, expression: &str) -> Result<Value, String> {
        let r = self.page_call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }),
        )?;
        if let Some(ex) = r.get("exceptionDetails") {
            return Err(format!(
                "JavaScript error: {}",
                ex["exception"]["description"].as_str().unwrap_or(&ex.to_string())
            ));
        }
        Ok(r["result"]["value"].clone())
    }

    /// Every console error, uncaught exception and error log entry (e.g. a resource
    /// that failed to load) the page produced so far.
    #[must_use]
    pub fn console_errors(&self) -> Vec<String> {
        self.events
            .iter()
            .filter_map(|e| {
                let p = &e["params"];
                match e["method"].as_str()? {
                    "Runtime.consoleAPICalled" if matches!(p["type"].as_str(), Some("error" | "assert")) => {
                        let args: Vec<String> = p["args"]
                            .as_array()
                            .map(|a| {
                                a.iter()
                                    .map(|x| x["value"].as_str().map_or_else(|| x.to_string(), String::from))
                                    .collect()
                            })
                            .unwrap_or_default();
                        Some(format!("console.{}: {}", p["type"].as_str().unwrap_or("error"), args.join(" ")))
                    }
                    "Runtime.exceptionThrown" => Some(format!(
                        "uncaught: {}",
                        p["exceptionDetails"]["exception"]["description"]
                            .as_str()
                            .or(p["exceptionDetails"]["text"].as_str())
                            .unwrap_or("?")
                    )),
                    "Log.entryAdded" if p["entry"]["level"] == "error" => Some(format!(
                        "log: {} {}",
                        p["entry"]["text"].as_str().unwrap_or("?"),
                        p["entry"]["url"].as_str().unwrap_or("")
                    )),
                    _ => None,
                }
            })
            .collect()
    }

    /// Saves a PNG screenshot, with CSS pixels scaled by `scale`, and returns its size in pixels.
    ///
    /// # Errors
    /// A protocol error, a selector that matches nothing, or when the file cannot be written.
    pub fn screenshot(&mut self, path: &Path, shot: Shot<'_>, scale: f64) -> Result<(u32, u32), String> {
        let m = self.page_call("Page.getLayoutMetrics", json!({}))?;
        let (content, view) = (&m["cssContentSize"], &m["cssLayoutViewport"]);
        let width = content["width"].as_f64().unwrap_or(1280.0).ceil();
        let height = match shot {
            Shot::Viewport => view["clientHeight"].as_f64().unwrap_or(800.0),
            Shot::FullPage => content["height"].as_f64().unwrap_or(800.0),
            Shot::Through(selector) => {
                let js = format!(
                    "(() => {{ const e = document.querySelector({}); return e ? e.getBoundingClientRect().bottom + window.scrollY : null; }})()",
                    json!(selector)
                );
                self.eval(&js)?.as_f64().ok_or_else(|| format!("no element matches {selector}"))? + 16.0
            }
        }
        .ceil();
        let (x, y) = match shot {
            Shot::Viewport => (view["pageX"].as_f64().unwrap_or(0.0), view["pageY"].as_f64().unwrap_or(0.0)),
            _ => (0.0, 0.0),
        };
        let shot = self.page_call(
            "Page.captureScreenshot",
            json!({ "format": "png", "captureBeyondViewport": !matches!(shot, Shot::Viewport),
                    "clip": { "x": x, "y": y, "width": width, "height": height, "scale": scale } }),
        )?;
        let data = shot["data"].as_str().ok_or("Page.captureScreenshot gave no data")?;
        let bytes = base64::engine::general_purpose::STANDARD.decode(data).map_err(|e| e.to_string())?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        common::image::write_atomic(path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(((width * scale).round() as u32, (height * scale).round() as u32))
    }

    /// The last lines Chromium wrote on stderr (for diagnosing a failure).
    #[must_use]
    pub fn stderr_tail(&self) -> String {
        self.stderr
            .lock()
            .map(|l| l.iter().rev().take(20).rev().cloned().collect::<Vec<_>>().join("\n"))
            .unwrap_or_default()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.call(None, "Browser.close", json!({}));
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if matches!(self.child.try_wait(), Ok(Some(_))) {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// Opens the protocol's WebSocket at `url` (`ws://127.0.0.1:PORT/devtools/browser/…`).
fn connect(url: &str) -> Result<WebSocket<TcpStream>, String> {
    let rest = url.strip_prefix("ws://").ok_or_else(|| format!("not a ws:// address: {url}"))?;
    let host = rest.split('/').next().unwrap_or(rest);
    let stream = TcpStream::connect(host).map_err(|e| format!("cannot connect to {host}: {e}"))?;
    // The handshake blocks (a busy machine may take seconds to answer it); afterwards
    // reads time out every 500 ms so that waiting for an answer can give up.
    stream.set_read_timeout(Some(Duration::from_secs(30))).map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let (mut socket, _) =
        tungstenite::client(url, stream).map_err(|e| format!("WebSocket handshake with {url}: {e}"))?;
    socket.get_mut().set_read_timeout(Some(Duration::from_millis(500))).map_err(|e| e.to_string())?;
    // The page's messages (a screenshot is many megabytes of base64) may be large.
    let mut config = *socket.get_config();
    config.max_message_size = Some(512 << 20);
    config.max_frame_size = Some(512 << 20);
    socket.set_config(|c| *c = config);
    Ok(socket)
}
