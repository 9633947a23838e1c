//! A read-only HTTP(S) store for `zarrs` that survives real servers: every request has a
//! connect timeout and a total timeout, and transient failures (connection errors, resets,
//! timeouts, 5xx, 408/429, bodies shorter than their `Content-Length`) are retried with
//! doubling back-off up to [`Network::attempts`] tries. Redirects are followed (at most 10).
//! A final failure is one line naming the URL (which names the chunk) and the attempts.
//!
//! Written here rather than taken from `zarrs_http` 0.3, which builds its `reqwest` client
//! with no timeout or retry and offers no way to add them: one stalled server would hang a
//! read, one reset would fail it.

use std::time::Duration;

use reqwest::StatusCode;
use reqwest::blocking::{Client, Response};
use reqwest::header::RANGE;
use zarrs::storage::byte_range::{ByteRange, ByteRangeIterator};
use zarrs::storage::{
    Bytes, MaybeBytes, MaybeBytesIterator, ReadableStorageTraits, StorageError, StoreKey,
};

/// How patient remote reads are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Network {
    /// Longest wait for a connection.
    pub connect_timeout: Duration,
    /// Longest a request may take, from sending it to the body's last byte.
    pub request_timeout: Duration,
    /// Tries per request, the first included (at least 1).
    pub attempts: u32,
    /// The wait before the second try; it doubles before each later one.
    pub first_backoff: Duration,
}

impl Network {
    /// The longest a request can take before it fails: every try timing out, and the waits
    /// between them.
    pub fn worst_case(&self) -> Duration {
        let tries = self.attempts.max(1);
        let waits: Duration = (0..tries - 1).map(|k| self.backoff(k)).sum();
        (self.connect_timeout + self.request_timeout) * tries + waits
    }

    /// The wait after failed try `k` (0-based).
    fn backoff(&self, k: u32) -> Duration {
        self.first_backoff.saturating_mul(1 << k.min(16))
    }
}

impl Default for Network {
    /// 10 s to connect, 30 s per request, 4 tries with 0.5, 1 and 2 s between them.
    fn default() -> Self {
        Self {
            connect_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(30),
            attempts: 4,
            first_backoff: Duration::from_millis(500),
        }
    }
}

/// Why one try failed.
enum Failure {
    /// Worth another try: the network or the server may recover.
    Transient(String),
    /// Another try would get the same answer.
    Permanent(String),
}

/// A store reading keys below a base URL.
#[derive(Debug)]
pub struct HttpStore {
    base: String,
    client: Client,
    network: Network,
}

impl HttpStore {
    /// A store below `base_url` (an `http://` or `https://` URL).
    pub fn new(base_url: &str, network: Network) -> Result<Self, String> {
        let parsed = reqwest::Url::parse(base_url).map_err(|e| format!("{base_url}: {e}"))?;
        if !matches!(parsed.scheme(), "http" | "https") {
            return Err(format!("{base_url}: not an http(s) URL"));
        }
        let client = Client::builder()
            .connect_timeout(network.connect_timeout)
            .timeout(network.request_timeout)
            .build()
            .map_err(|e| format!("{base_url}: {e}"))?;
        Ok(Self {
            base: base_url.trim_end_matches('/').to_owned(),
            client,
            network,
        })
    }

    /// The URL of `key`.
    fn url(&self, key: &StoreKey) -> String {
        let key = key.as_str().trim_start_matches('/');
        if key.is_empty() {
            self.base.clone()
        } else {
            format!("{}/{key}", self.base)
        }
    }

    /// Runs `once` until it succeeds, fails for good, or the tries are spent.
    fn retried<T>(
        &self,
        what: &str,
        mut once: impl FnMut() -> Result<T, Failure>,
    ) -> Result<T, StorageError> {
        let tries = self.network.attempts.max(1);
        let mut k = 0;
        loop {
            match once() {
                Ok(value) => return Ok(value),
                Err(Failure::Permanent(why)) => {
                    return Err(StorageError::Other(format!("{what}: {why}")));
                }
                Err(Failure::Transient(why)) if k + 1 >= tries => {
                    let s = if tries == 1 { "" } else { "s" };
                    return Err(StorageError::Other(format!(
                        "{what}: {why} (after {tries} attempt{s})"
                    )));
                }
                Err(Failure::Transient(_)) => {
                    std::thread::sleep(self.network.backoff(k));
                    k += 1;
                }
            }
        }
    }

    /// One GET of `url` with an optional `Range` header: the status and the whole body.
    fn get_once(&self, url: &str, range: Option<&str>) -> Result<(StatusCode, Bytes), Failure> {
        let mut request = self.client.get(url);
        if let Some(range) = range {
            request = request.header(RANGE, range);
        }
        let response = request.send().map_err(|e| transport(&e))?;
        let status = response.status();
        if status == StatusCode::NOT_FOUND {
            return Ok((status, Bytes::new()));
        }
        check_status(&response)?;
        let promised = response.content_length();
        let body = response.bytes().map_err(|e| transport(&e))?;
        if let Some(promised) = promised
            && body.len() as u64 != promised
        {
            return Err(Failure::Transient(format!(
                "the body has {} of its {promised} bytes",
                body.len()
            )));
        }
        Ok((status, body))
    }
}

/// A transport error (connect, reset, timeout, truncated body): always transient.
fn transport(e: &reqwest::Error) -> Failure {
    let kind = if e.is_timeout() {
        "timed out"
    } else if e.is_connect() {
        "could not connect"
    } else if e.is_redirect() {
        return Failure::Permanent(format!("too many redirects: {}", one_line(e)));
    } else {
        "the connection failed"
    };
    Failure::Transient(format!("{kind} ({})", one_line(e)))
}

/// `e` and its sources on one line.
fn one_line(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let more = s.to_string();
        if !text.contains(&more) {
            text.push_str(": ");
            text.push_str(&more);
        }
        source = s.source();
    }
    text.replace(['\n', '\r'], " ")
}

/// Success passes; 408, 429 and 5xx are transient; any other status is permanent.
fn check_status(response: &Response) -> Result<(), Failure> {
    let status = response.status();
    if status.is_success() {
        return Ok(());
    }
    let why = format!("the server answered {status}");
    if status.is_server_error()
        || status == StatusCode::REQUEST_TIMEOUT
        || status == StatusCode::TOO_MANY_REQUESTS
    {
        Err(Failure::Transient(why))
    } else {
        Err(Failure::Permanent(why))
    }
}

/// The `Range` header value of `range`.
fn range_header(range: &ByteRange) -> String {
    match *range {
        ByteRange::FromStart(start, None) => format!("bytes={start}-"),
        ByteRange::FromStart(start, Some(length)) => {
            format!(
                "bytes={start}-{}",
                start.saturating_add(length).saturating_sub(1)
            )
        }
        ByteRange::Suffix(length) => format!("bytes=-{length}"),
    }
}

/// The span of `ranges` when each has a start and a length.
fn span(ranges: &[ByteRange]) -> Option<ByteRange> {
    let mut bounds: Option<(u64, u64)> = None;
    for range in ranges {
        let ByteRange::FromStart(start, Some(length)) = *range else {
            return None;
        };
        let end = start.saturating_add(length);
        bounds = Some(bounds.map_or((start, end), |(lo, hi)| (lo.min(start), hi.max(end))));
    }
    bounds.map(|(lo, hi)| ByteRange::FromStart(lo, Some(hi - lo)))
}

/// The part of a whole value `body` that `range` names, or why it cannot be.
fn slice_of(body: &Bytes, range: &ByteRange) -> Result<Bytes, String> {
    let size = body.len() as u64;
    if !super::local_store::within(range, size) {
        return Err(format!("{range} lies outside the value's {size} bytes"));
    }
    let (start, end) = (range.start(size), range.end(size));
    Ok(body.slice(start as usize..end as usize))
}

impl ReadableStorageTraits for HttpStore {
    fn get(&self, key: &StoreKey) -> Result<MaybeBytes, StorageError> {
        let url = self.url(key);
        let (status, body) = self.retried(&format!("GET {url}"), || self.get_once(&url, None))?;
        Ok((status != StatusCode::NOT_FOUND).then_some(body))
    }

    fn get_partial_many<'a>(
        &'a self,
        key: &StoreKey,
        byte_ranges: ByteRangeIterator<'a>,
    ) -> Result<MaybeBytesIterator<'a>, StorageError> {
        // One single-range request however many ranges (multipart answers are where servers
        // differ most, and a partial decoder may ask for hundreds of rows of one chunk): one
        // range as it is, several by their span when each has a start and a length, else the
        // whole value.
        let ranges: Vec<ByteRange> = byte_ranges.collect();
        let asked = match ranges.as_slice() {
            [one] => Some(*one),
            many => span(many),
        }
        .filter(|r| !matches!(r, ByteRange::FromStart(_, Some(0)) | ByteRange::Suffix(0)));
        let url = self.url(key);
        let header = asked.as_ref().map(range_header);
        let what = match &header {
            Some(h) => format!("GET {url} ({h})"),
            None => format!("GET {url}"),
        };
        let (status, body) = self.retried(&what, || self.get_once(&url, header.as_deref()))?;
        if status == StatusCode::NOT_FOUND {
            return Ok(None);
        }
        let fail = |why: String| StorageError::Other(format!("{what}: {why}"));
        let parts: Vec<Result<Bytes, StorageError>> = match (status, asked) {
            (StatusCode::PARTIAL_CONTENT, Some(asked)) => {
                let expected = match asked {
                    ByteRange::FromStart(_, length) => length,
                    ByteRange::Suffix(length) => Some(length),
                };
                if let Some(l) = expected
                    && body.len() as u64 != l
                {
                    return Err(fail(format!("{} bytes for a range of {l}", body.len())));
                }
                match asked {
                    // `body` starts at `lo`; every range is a `FromStart` at or after it.
                    ByteRange::FromStart(lo, _) => ranges
                        .iter()
                        .map(|r| {
                            let ByteRange::FromStart(start, length) = *r else {
                                return Ok(body.clone());
                            };
                            slice_of(&body, &ByteRange::FromStart(start - lo, length)).map_err(fail)
                        })
                        .collect(),
                    ByteRange::Suffix(_) => vec![Ok(body)],
                }
            }
            (StatusCode::PARTIAL_CONTENT, None) => {
                return Err(fail("a partial answer for the whole value".to_owned()));
            }
            // The whole value: asked for, or a range the server ignored.
            _ => ranges
                .iter()
                .map(|r| slice_of(&body, r).map_err(fail))
                .collect(),
        };
        Ok(Some(Box::new(parts.into_iter())))
    }

    fn size_key(&self, key: &StoreKey) -> Result<Option<u64>, StorageError> {
        let url = self.url(key);
        self.retried(&format!("HEAD {url}"), || {
            let response = self.client.head(&url).send().map_err(|e| transport(&e))?;
            if response.status() == StatusCode::NOT_FOUND {
                return Ok(None);
            }
            check_status(&response)?;
            response
                .content_length()
                .map(Some)
                .ok_or_else(|| Failure::Permanent("no Content-Length".to_owned()))
        })
    }

    fn supports_get_partial(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_headers_and_spans() {
        assert_eq!(range_header(&ByteRange::FromStart(4, Some(3))), "bytes=4-6");
        assert_eq!(range_header(&ByteRange::FromStart(4, None)), "bytes=4-");
        assert_eq!(range_header(&ByteRange::Suffix(16)), "bytes=-16");
        let rows = [
            ByteRange::FromStart(40, Some(8)),
            ByteRange::FromStart(8, Some(8)),
            ByteRange::FromStart(24, Some(4)),
        ];
        assert_eq!(span(&rows), Some(ByteRange::FromStart(8, Some(40))));
        assert_eq!(span(&[rows[0], ByteRange::Suffix(4)]), None);
        assert_eq!(span(&[]), None);
    }

    #[test]
    fn slices_of_a_whole_value() {
        let body = Bytes::from_static(b"0123456789");
        let part = |r| slice_of(&body, &r);
        assert_eq!(part(ByteRange::FromStart(2, Some(3))).unwrap(), "234");
        assert_eq!(part(ByteRange::Suffix(2)).unwrap(), "89");
        assert_eq!(part(ByteRange::FromStart(10, None)).unwrap(), "");
        assert!(part(ByteRange::FromStart(8, Some(3))).is_err());
        assert!(part(ByteRange::FromStart(11, None)).is_err());
        assert!(part(ByteRange::Suffix(11)).is_err());
    }

    #[test]
    fn the_worst_case_adds_every_timeout_and_wait() {
        let network = Network::default();
        // 4 × (10 + 30) s, and 0.5 + 1 + 2 s between.
        assert_eq!(network.worst_case(), Duration::from_millis(163_500));
    }
}
