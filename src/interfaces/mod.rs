//! ROS 2 Jazzy messages without ROS: serde structs of the standard messages the node and the
//! MCAP replay use and of our own `contour_grouping_msgs`, their CDR encoding (as rosidl's
//! Fast CDR type support writes it), their `ros2msg` schema texts, image decoding, and the
//! conversion of a [`crate::FrameResult`] to the messages the node publishes.
//!
//! Compiled without the `ros` feature: the replay reads and writes the same bytes from MCAP.
//! The `.msg` files (`defs/` for Jazzy's, `msgs/msg/` for ours) are the single source of truth;
//! unit tests check every struct's fields against them.

#[cfg(test)]
mod agreement;
pub mod contour;
pub mod image;
pub mod markers;
pub mod msg;
pub mod schema;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

pub use self::image::{DecodedImage, ImageLimits, decode_compressed, decode_image, gray_to_image};
pub use contour::{ContourArray, ContourDetection, ContourSegment, SkeletonPoint};
pub use markers::{MarkerStyle, frame_markers, head_pose, particle_poses, walk_path};
pub use msg::{
    ColorRGBA, CompressedImage, Duration, Header, Image, Marker, MarkerArray, MeshFile, Path,
    Point, Pose, PoseArray, PoseStamped, Quaternion, Time, UVCoordinate, Vector3,
};

/// A ROS 2 message type: its package and name, serde in the field order of its `.msg`.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// The interface package, e.g. `sensor_msgs`.
    const PACKAGE: &'static str;
    /// The type name, e.g. `Image`.
    const NAME: &'static str;

    /// `package/msg/Name`, the name MCAP schemas and ROS tools use.
    fn type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The `ros2msg` schema text: this type's `.msg` then every dependency's, as MCAP and
    /// rosbag2 store them.
    fn schema() -> String {
        schema::schema_text(&format!("{}/{}", Self::PACKAGE, Self::NAME))
            .expect("every RosMessage has its .msg embedded (checked by a unit test)")
    }
}

/// The 4-byte encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Serialises a message as a DDS serialized payload: `CDR_LE` header then CDR, as rosbag2 and
/// MCAP store ROS 2 messages.
pub fn to_cdr<M: Serialize>(msg: &M) -> Result<Vec<u8>> {
    let body = cdr_encoding::to_vec::<M, byteorder_le::LittleEndian>(msg)
        .map_err(|e| Error::input("CDR encoding", e))?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Deserialises a DDS serialized payload (`CDR_LE` or `CDR_BE` header then CDR).
pub fn from_cdr<M: RosMessage>(bytes: &[u8]) -> Result<M> {
    let what = || format!("CDR message {}", M::type_name());
    let Some((head, body)) = bytes.split_first_chunk::<4>() else {
        return Err(Error::input(
            what(),
            format!(
                "{} bytes, shorter than the encapsulation header",
                bytes.len()
            ),
        ));
    };
    let decoded = match (head[0], head[1]) {
        (0, 1) => cdr_encoding::from_bytes::<M, byteorder_le::LittleEndian>(body),
        (0, 0) => cdr_encoding::from_bytes::<M, byteorder_le::BigEndian>(body),
        _ => {
            return Err(Error::input(
                what(),
                format!(
                    "unsupported encapsulation {:02x}{:02x} (want CDR_LE or CDR_BE)",
                    head[0], head[1]
                ),
            ));
        }
    };
    decoded.map(|(m, _)| m).map_err(|e| Error::input(what(), e))
}

/// cdr-encoding is generic over the `byteorder` crate's byte orders.
mod byteorder_le {
    pub use byteorder::{BigEndian, LittleEndian};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_encoded_like_fast_cdr() {
        let h = Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "ab".into(),
        };
        let bytes = to_cdr(&h).unwrap();
        // sec, nanosec, string length 3 (with NUL), "ab\0".
        assert_eq!(
            bytes,
            [
                0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0
            ]
        );
        assert_eq!(from_cdr::<Header>(&bytes).unwrap(), h);
    }

    #[test]
    fn float64_after_uint32_is_aligned_to_8() {
        // ContourArray: header (4+4+4+"\0"=13 bytes), pad to 16, width, height, pad to 24, f64.
        let msg = ContourArray {
            width: 3,
            height: 4,
            processing_ms: 1.5,
            ..ContourArray::default()
        };
        let bytes = to_cdr(&msg).unwrap();
        assert_eq!(&bytes[4 + 16..4 + 24], &[3, 0, 0, 0, 4, 0, 0, 0]);
        assert_eq!(&bytes[4 + 24..4 + 32], &1.5f64.to_le_bytes());
    }

    #[test]
    fn bad_payloads_are_named_errors() {
        let e = from_cdr::<Image>(&[0, 1]).unwrap_err().to_string();
        assert!(e.contains("sensor_msgs/msg/Image"), "{e}");
        let e = from_cdr::<Image>(&[0, 9, 0, 0, 1]).unwrap_err().to_string();
        assert!(e.contains("encapsulation"), "{e}");
        let e = from_cdr::<Image>(&[0, 1, 0, 0, 1]).unwrap_err().to_string();
        assert!(e.contains("sensor_msgs/msg/Image"), "{e}");
    }
}
