//! Safe wrapper over Debian's liblcm (C, through a hand-written FFI).
//!
//! * [`Lcm::new`] / [`Lcm::from_env`] create an instance for a URL; the default is
//!   [`DEFAULT_URL`] (`udpm://239.255.76.67:7667?ttl=0`), `LCM_DEFAULT_URL`
//!   overrides it, and a `udpm://` URL without `ttl=0` is refused unless
//!   [`UrlPolicy::AllowNonzeroTtl`] is given, so nothing leaves the host by
//!   accident. `memq://` works for in-process use.
//! * [`Lcm::subscribe`] decodes into a [`Message`] type; a buffer that does not
//!   decode is not handed to the callback but returned from
//!   [`Lcm::handle_timeout`] as [`BusError::Decode`] — the caller logs it and
//!   keeps serving, the subscription stays active.
//! * [`Lcm::subscribe_raw`] hands over channel, bytes and receive time for every
//!   channel matching a regular expression (the recorder uses `.*`).
//! * A panic inside a callback is caught before it reaches C and returned from
//!   [`Lcm::handle_timeout`] as [`BusError::HandlerPanic`].
//! * [`Lcm::publisher`] gives a cloneable, thread-safe [`Publisher`] (liblcm's
//!   publish is thread-safe), so a callback or another thread can publish while
//!   this thread handles.
//! * [`Lcm::fileno`] is the descriptor to poll for readability.
//! * A udpm URL without `recv_buf_size` gets [`UDPM_RECV_BUF_SIZE`], so a depth
//!   frame fits the socket buffer (see [`effective_url`]).
//!
//! liblcm's udpm provider publishes an `LCM_SELF_TEST` message on start; it is
//! never delivered to subscriptions.

use std::collections::{BTreeMap, VecDeque};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::os::fd::{AsRawFd, RawFd};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::NonNull;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::{DecodeError, Message};

/// The chairlift default: LCM's standard multicast group, never beyond this host.
pub const DEFAULT_URL: &str = "udpm://239.255.76.67:7667?ttl=0";
/// The environment variable liblcm itself honours; chairlift honours it too.
pub const URL_ENV: &str = "LCM_DEFAULT_URL";
/// Channel liblcm's udpm provider uses for its start-up self test; never delivered.
pub const SELF_TEST_CHANNEL: &str = "LCM_SELF_TEST";

#[allow(non_camel_case_types)]
mod ffi {
    use std::ffi::{c_char, c_int, c_uint, c_void};

    #[repr(C)]
    pub struct lcm_t {
        _private: [u8; 0],
    }
    #[repr(C)]
    pub struct lcm_subscription_t {
        _private: [u8; 0],
    }
    /// `struct _lcm_recv_buf_t` of `<lcm/lcm.h>`.
    #[repr(C)]
    pub struct lcm_recv_buf_t {
        pub data: *mut c_void,
        pub data_size: u32,
        pub recv_utime: i64,
        pub lcm: *mut lcm_t,
    }
    pub type lcm_msg_handler_t =
        unsafe extern "C" fn(rbuf: *const lcm_recv_buf_t, channel: *const c_char, user: *mut c_void);

    #[link(name = "lcm")]
    extern "C" {
        pub fn lcm_create(provider: *const c_char) -> *mut lcm_t;
        pub fn lcm_destroy(lcm: *mut lcm_t);
        pub fn lcm_get_fileno(lcm: *mut lcm_t) -> c_int;
        pub fn lcm_subscribe(
            lcm: *mut lcm_t,
            channel: *const c_char,
            handler: lcm_msg_handler_t,
            userdata: *mut c_void,
        ) -> *mut lcm_subscription_t;
        pub fn lcm_unsubscribe(lcm: *mut lcm_t, handler: *mut lcm_subscription_t) -> c_int;
        pub fn lcm_publish(lcm: *mut lcm_t, channel: *const c_char, data: *const c_void, datalen: c_uint)
            -> c_int;
        pub fn lcm_handle_timeout(lcm: *mut lcm_t, timeout_millis: c_int) -> c_int;
    }
}

/// Everything the transport can report; each names the URL or channel involved.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error("LCM URL {url:?}: {problem}")]
    BadUrl { url: String, problem: String },
    #[error("liblcm could not create an instance for {url:?} (see liblcm's message above)")]
    Create { url: String },
    #[error("channel name {channel:?}: {problem}")]
    BadChannel { channel: String, problem: String },
    #[error("message on {channel:?} is {len} bytes, more than LCM can carry")]
    TooLarge { channel: String, len: usize },
    #[error("message for {channel:?} does not encode")]
    Encode {
        channel: String,
        #[source]
        source: crate::EncodeError,
    },
    #[error("liblcm failed to publish on {channel:?}")]
    Publish { channel: String },
    #[error("liblcm refused the subscription to {channel:?}")]
    Subscribe { channel: String },
    #[error("message on {channel:?} does not decode")]
    Decode {
        channel: String,
        #[source]
        source: DecodeError,
    },
    #[error("the handler for {channel:?} panicked: {message}")]
    HandlerPanic { channel: String, message: String },
    #[error("liblcm's handle failed: {0}")]
    Handle(std::io::Error),
    #[error("unknown subscription id {0}")]
    UnknownSubscription(u64),
}

/// Whether a udpm URL may have a time-to-live other than 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UrlPolicy {
    /// Refuse a `udpm://` URL that does not say `ttl=0` (the chairlift rule).
    #[default]
    LocalOnly,
    /// Accept any URL (multicast may leave the host).
    AllowNonzeroTtl,
}

/// The URL to use: an explicit one, else `$LCM_DEFAULT_URL` (given as `env`), else
/// [`DEFAULT_URL`]. Empty strings count as absent.
pub fn resolve_url(explicit: Option<&str>, env: Option<&str>) -> String {
    explicit
        .filter(|s| !s.is_empty())
        .or(env.filter(|s| !s.is_empty()))
        .unwrap_or(DEFAULT_URL)
        .to_string()
}

/// Checks a URL against the policy: a `udpm://` URL must carry `ttl=0`.
pub fn check_url(url: &str, policy: UrlPolicy) -> Result<(), BusError> {
    let bad = |problem: &str| BusError::BadUrl { url: url.to_string(), problem: problem.to_string() };
    if url.contains('\0') {
        return Err(bad("contains a NUL byte"));
    }
    let Some((provider, rest)) = url.split_once("://") else {
        return Err(bad("expected PROVIDER://[ADDRESS][?OPTIONS], e.g. memq:// or udpm://239.255.76.67:7667?ttl=0"));
    };
    if provider != "udpm" || policy == UrlPolicy::AllowNonzeroTtl {
        return Ok(());
    }
    let options: BTreeMap<&str, &str> = rest
        .split_once('?')
        .map(|(_, q)| q.split('&').filter_map(|kv| kv.split_once('=')).collect())
        .unwrap_or_default();
    match options.get("ttl") {
        Some(&"0") => Ok(()),
        Some(ttl) => Err(bad(&format!(
            "ttl={ttl} would let multicast leave this host; chairlift requires ttl=0"
        ))),
        None => Err(bad("a udpm URL must say ttl=0 so multicast stays on this host")),
    }
}

/// Receive buffer chairlift asks for on udpm (`recv_buf_size`) unless the URL
/// sets one: a 640x480 depth frame is about 600 kB of back-to-back fragments,
/// more than Linux's default socket buffer (208 kB) holds, so without this the
/// frames are silently lost. The kernel caps it at `net.core.rmem_max`.
pub const UDPM_RECV_BUF_SIZE: usize = 8 * 1024 * 1024;

/// The URL handed to liblcm: a udpm URL without `recv_buf_size` gets
/// [`UDPM_RECV_BUF_SIZE`]; any other URL is used as it is.
pub fn effective_url(url: &str) -> String {
    if !url.starts_with("udpm://") || url.contains("recv_buf_size=") {
        return url.to_string();
    }
    let sep = if url.contains('?') { '&' } else { '?' };
    format!("{url}{sep}recv_buf_size={UDPM_RECV_BUF_SIZE}")
}

/// `e` and its sources, "outer: inner: innermost", for one log line.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cur = c.source();
    }
    s
}

/// One received message as liblcm delivers it.
#[derive(Debug, Clone, Copy)]
pub struct RawMessage<'a> {
    pub channel: &'a str,
    pub data: &'a [u8],
    /// Receive time, microseconds since the epoch (liblcm's clock).
    pub recv_utime: i64,
}

/// Identifies a subscription for [`Lcm::unsubscribe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SubscriptionId(pub u64);

type Callback = Box<dyn FnMut(&RawMessage<'_>) -> Result<(), BusError> + Send>;

/// What liblcm's callback needs: our closure and the errors it produced.
struct SubState {
    callback: Callback,
    pending: Vec<BusError>,
}

/// Owns the `lcm_t`; shared between [`Lcm`] and its [`Publisher`]s.
struct Handle {
    ptr: NonNull<ffi::lcm_t>,
    url: String,
}

// SAFETY: liblcm's publish is thread-safe (it locks internally) and the pointer is
// only destroyed once, in Drop, when no Publisher or Lcm refers to it any more.
// Handling (`lcm_handle_timeout`) needs `&mut Lcm`, so it never runs twice at once.
unsafe impl Send for Handle {}
unsafe impl Sync for Handle {}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: created by lcm_create, destroyed exactly once here.
        unsafe { ffi::lcm_destroy(self.ptr.as_ptr()) }
    }
}

impl Handle {
    fn publish(&self, channel: &str, data: &[u8]) -> Result<(), BusError> {
        let c_channel = channel_cstring(channel)?;
        let len = c_uint::try_from(data.len())
            .map_err(|_| BusError::TooLarge { channel: channel.to_string(), len: data.len() })?;
        // SAFETY: valid instance, NUL-terminated channel, data valid for len bytes.
        let rc = unsafe {
            ffi::lcm_publish(self.ptr.as_ptr(), c_channel.as_ptr(), data.as_ptr().cast::<c_void>(), len)
        };
        if rc == 0 {
            Ok(())
        } else {
            Err(BusError::Publish { channel: channel.to_string() })
        }
    }
}

fn channel_cstring(channel: &str) -> Result<CString, BusError> {
    if channel.is_empty() {
        return Err(BusError::BadChannel { channel: channel.into(), problem: "empty".into() });
    }
    CString::new(channel)
        .map_err(|_| BusError::BadChannel { channel: channel.into(), problem: "contains a NUL byte".into() })
}

fn encode_for<M: Message>(channel: &str, message: &M) -> Result<Vec<u8>, BusError> {
    message.try_encode().map_err(|source| BusError::Encode { channel: channel.into(), source })
}

/// A cheap, cloneable, thread-safe handle that can only publish.
#[derive(Clone)]
pub struct Publisher {
    handle: Arc<Handle>,
}

impl Publisher {
    /// Publishes bytes as they are (they should start with a type's fingerprint).
    pub fn publish_raw(&self, channel: &str, data: &[u8]) -> Result<(), BusError> {
        self.handle.publish(channel, data)
    }
    /// Encodes and publishes a message.
    pub fn publish<M: Message>(&self, channel: &str, message: &M) -> Result<(), BusError> {
        self.handle.publish(channel, &encode_for(channel, message)?)
    }
    /// The URL of the instance this publisher belongs to.
    pub fn url(&self) -> &str {
        &self.handle.url
    }
}

/// An LCM instance: publish, subscribe, handle.
pub struct Lcm {
    handle: Arc<Handle>,
    subscriptions: BTreeMap<SubscriptionId, (NonNull<ffi::lcm_subscription_t>, Box<SubState>)>,
    next_id: u64,
    pending: VecDeque<BusError>,
}

// SAFETY: the subscription pointers and states are only touched through &mut self;
// every callback is `Send`; see `Handle` for the instance itself.
unsafe impl Send for Lcm {}

impl Lcm {
    /// Creates an instance for `url` under the chairlift rule (udpm needs ttl=0).
    pub fn new(url: &str) -> Result<Self, BusError> {
        Self::with_policy(url, UrlPolicy::LocalOnly)
    }

    /// `$LCM_DEFAULT_URL` if set, else [`DEFAULT_URL`]; udpm needs ttl=0.
    pub fn from_env() -> Result<Self, BusError> {
        Self::new(&resolve_url(None, std::env::var(URL_ENV).ok().as_deref()))
    }

    /// An explicit URL if given, else as [`Lcm::from_env`].
    pub fn from_url_or_env(url: Option<&str>, policy: UrlPolicy) -> Result<Self, BusError> {
        Self::with_policy(&resolve_url(url, std::env::var(URL_ENV).ok().as_deref()), policy)
    }

    pub fn with_policy(url: &str, policy: UrlPolicy) -> Result<Self, BusError> {
        check_url(url, policy)?;
        let effective = effective_url(url);
        let c_url = CString::new(effective.as_str()).map_err(|_| BusError::BadUrl {
            url: url.to_string(),
            problem: "contains a NUL byte".into(),
        })?;
        // SAFETY: NUL-terminated string; liblcm returns NULL on failure.
        let ptr = unsafe { ffi::lcm_create(c_url.as_ptr()) };
        let ptr = NonNull::new(ptr).ok_or_else(|| BusError::Create { url: url.to_string() })?;
        Ok(Lcm {
            handle: Arc::new(Handle { ptr, url: url.to_string() }),
            subscriptions: BTreeMap::new(),
            next_id: 0,
            pending: VecDeque::new(),
        })
    }

    pub fn url(&self) -> &str {
        &self.handle.url
    }

    /// A thread-safe publishing handle on the same instance.
    pub fn publisher(&self) -> Publisher {
        Publisher { handle: Arc::clone(&self.handle) }
    }

    pub fn publish_raw(&self, channel: &str, data: &[u8]) -> Result<(), BusError> {
        self.handle.publish(channel, data)
    }

    pub fn publish<M: Message>(&self, channel: &str, message: &M) -> Result<(), BusError> {
        self.handle.publish(channel, &encode_for(channel, message)?)
    }

    /// Every message on a channel matching `channel_regex` (liblcm anchors it: `.*`
    /// for all, `CAM_.*`, or a plain name) is handed over undecoded.
    pub fn subscribe_raw<F>(&mut self, channel_regex: &str, mut callback: F) -> Result<SubscriptionId, BusError>
    where
        F: FnMut(&RawMessage<'_>) + Send + 'static,
    {
        self.subscribe_inner(
            channel_regex,
            Box::new(move |m| {
                callback(m);
                Ok(())
            }),
        )
    }

    /// Messages on `channel` (a name or a regex) decoded as `M`. A buffer that does
    /// not decode is returned from [`Lcm::handle_timeout`] as [`BusError::Decode`].
    pub fn subscribe<M, F>(&mut self, channel: &str, mut callback: F) -> Result<SubscriptionId, BusError>
    where
        M: Message,
        F: FnMut(&str, M) + Send + 'static,
    {
        self.subscribe_inner(
            channel,
            Box::new(move |m| match M::decode(m.data) {
                Ok(msg) => {
                    callback(m.channel, msg);
                    Ok(())
                }
                Err(source) => Err(BusError::Decode { channel: m.channel.to_string(), source }),
            }),
        )
    }

    fn subscribe_inner(&mut self, channel: &str, callback: Callback) -> Result<SubscriptionId, BusError> {
        let c_channel = channel_cstring(channel)?;
        let mut state = Box::new(SubState { callback, pending: Vec::new() });
        let user: *mut SubState = &mut *state;
        // SAFETY: valid instance; `state` lives (boxed, address stable) until after
        // lcm_unsubscribe or lcm_destroy, see `unsubscribe` and `Drop`.
        let sub = unsafe {
            ffi::lcm_subscribe(self.handle.ptr.as_ptr(), c_channel.as_ptr(), trampoline, user.cast::<c_void>())
        };
        let sub = NonNull::new(sub).ok_or_else(|| BusError::Subscribe { channel: channel.to_string() })?;
        let id = SubscriptionId(self.next_id);
        self.next_id += 1;
        self.subscriptions.insert(id, (sub, state));
        Ok(id)
    }

    pub fn unsubscribe(&mut self, id: SubscriptionId) -> Result<(), BusError> {
        let (sub, state) = self.subscriptions.remove(&id).ok_or(BusError::UnknownSubscription(id.0))?;
        // SAFETY: `sub` came from lcm_subscribe on this instance and is removed once.
        unsafe { ffi::lcm_unsubscribe(self.handle.ptr.as_ptr(), sub.as_ptr()) };
        self.pending.extend(state.pending);
        Ok(())
    }

    /// Waits up to `timeout` for one message and dispatches it to every matching
    /// subscription. `Ok(true)`: a message was handled; `Ok(false)`: timed out (or
    /// interrupted by a signal). An error from a callback (decode failure, panic) is
    /// returned here, one per call, before waiting for anything new.
    pub fn handle_timeout(&mut self, timeout: Duration) -> Result<bool, BusError> {
        if let Some(e) = self.pending.pop_front() {
            return Err(e);
        }
        let millis = c_int::try_from(timeout.as_millis()).unwrap_or(c_int::MAX);
        // SAFETY: valid instance; callbacks only touch their own SubState.
        let rc = unsafe { ffi::lcm_handle_timeout(self.handle.ptr.as_ptr(), millis) };
        let os_error = (rc < 0).then(std::io::Error::last_os_error);
        for (_, state) in self.subscriptions.values_mut() {
            self.pending.extend(state.pending.drain(..));
        }
        if let Some(e) = self.pending.pop_front() {
            return Err(e);
        }
        match os_error {
            None => Ok(rc > 0),
            Some(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(false),
            Some(e) => Err(BusError::Handle(e)),
        }
    }

    /// One serving round of a process: every message already waiting (at most
    /// `max`, so a flood cannot starve the caller), then up to `timeout` for more.
    /// Messages that did not decode or whose handler panicked come back as a list —
    /// the process logs them and keeps serving; any other bus error ends the round.
    pub fn serve(&mut self, timeout: Duration, max: usize) -> Result<Vec<BusError>, BusError> {
        let deadline = Instant::now() + timeout;
        let mut bad = Vec::new();
        for _ in 0..max {
            match self.handle_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e @ (BusError::Decode { .. } | BusError::HandlerPanic { .. })) => bad.push(e),
                Err(e) => return Err(e),
            }
        }
        Ok(bad)
    }

    /// Handles messages until `done()` is true or `timeout` has passed; returns
    /// whether `done()` became true. Callback errors are returned at once.
    pub fn handle_until(&mut self, timeout: Duration, mut done: impl FnMut() -> bool) -> Result<bool, BusError> {
        let deadline = Instant::now() + timeout;
        while !done() {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(false);
            }
            self.handle_timeout(left.min(Duration::from_millis(100)))?;
        }
        Ok(true)
    }

    /// The descriptor that becomes readable when a message is waiting.
    pub fn fileno(&self) -> RawFd {
        // SAFETY: valid instance.
        unsafe { ffi::lcm_get_fileno(self.handle.ptr.as_ptr()) }
    }
}

impl AsRawFd for Lcm {
    fn as_raw_fd(&self) -> RawFd {
        self.fileno()
    }
}

impl Drop for Lcm {
    fn drop(&mut self) {
        // Publishers may keep the instance alive; make sure liblcm can no longer
        // call into the states we are about to free.
        for (sub, _) in self.subscriptions.values() {
            // SAFETY: each subscription is unsubscribed exactly once.
            unsafe { ffi::lcm_unsubscribe(self.handle.ptr.as_ptr(), sub.as_ptr()) };
        }
    }
}

/// liblcm's callback: never lets a panic unwind into C.
unsafe extern "C" fn trampoline(rbuf: *const ffi::lcm_recv_buf_t, channel: *const c_char, user: *mut c_void) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: liblcm passes the `SubState` we registered, valid while subscribed,
        // and only from the thread that runs lcm_handle_timeout (which holds &mut Lcm).
        let state = unsafe { &mut *user.cast::<SubState>() };
        // SAFETY: liblcm passes a NUL-terminated channel name and a receive buffer
        // valid for the duration of the call.
        let (channel, rbuf) = unsafe { (CStr::from_ptr(channel), &*rbuf) };
        let channel = channel.to_string_lossy();
        if channel == SELF_TEST_CHANNEL {
            return;
        }
        let data: &[u8] = if rbuf.data.is_null() || rbuf.data_size == 0 {
            &[]
        } else {
            // SAFETY: liblcm's buffer holds data_size bytes.
            unsafe { std::slice::from_raw_parts(rbuf.data.cast::<u8>(), rbuf.data_size as usize) }
        };
        let message = RawMessage { channel: &channel, data, recv_utime: rbuf.recv_utime };
        let callback = &mut state.callback;
        let result = catch_unwind(AssertUnwindSafe(|| callback(&message)));
        match result {
            Ok(Ok(())) => {}
            Ok(Err(e)) => state.pending.push(e),
            Err(payload) => state.pending.push(BusError::HandlerPanic {
                channel: channel.to_string(),
                message: panic_message(payload.as_ref()),
            }),
        }
    }));
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn url_resolution_prefers_explicit_then_env_then_default() {
        assert_eq!(resolve_url(Some("memq://"), Some("udpm://1.2.3.4:5?ttl=0")), "memq://");
        assert_eq!(resolve_url(None, Some("udpm://1.2.3.4:5?ttl=0")), "udpm://1.2.3.4:5?ttl=0");
        assert_eq!(resolve_url(Some(""), Some("")), DEFAULT_URL);
        assert_eq!(resolve_url(None, None), DEFAULT_URL);
    }

    #[test]
    fn udpm_gets_a_large_receive_buffer_unless_the_url_sets_one() {
        assert_eq!(effective_url(DEFAULT_URL), format!("{DEFAULT_URL}&recv_buf_size={UDPM_RECV_BUF_SIZE}"));
        let own = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=100000";
        assert_eq!(effective_url(own), own);
        assert_eq!(effective_url("udpm://239.255.76.67:7667"), format!("udpm://239.255.76.67:7667?recv_buf_size={UDPM_RECV_BUF_SIZE}"));
        assert_eq!(effective_url("memq://"), "memq://");
    }

    #[test]
    fn udpm_without_ttl_zero_is_refused_unless_allowed() {
        assert!(check_url(DEFAULT_URL, UrlPolicy::LocalOnly).is_ok());
        assert!(check_url("udpm://239.255.76.67:7667?recv_buf_size=1000&ttl=0", UrlPolicy::LocalOnly).is_ok());
        assert!(check_url("memq://", UrlPolicy::LocalOnly).is_ok());
        for bad in ["udpm://239.255.76.67:7667", "udpm://239.255.76.67:7667?ttl=1", "udpm://x?ttl=01", "nonsense"] {
            let e = check_url(bad, UrlPolicy::LocalOnly).unwrap_err();
            assert!(matches!(e, BusError::BadUrl { .. }), "{bad}: {e}");
            assert!(e.to_string().contains(bad), "error names the URL: {e}");
        }
        assert!(check_url("udpm://239.255.76.67:7667?ttl=1", UrlPolicy::AllowNonzeroTtl).is_ok());
    }
}
