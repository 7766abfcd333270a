//! CPU backend selection. `flex` (burn's successor to ndarray, the default feature) and
//! `ndarray` are both supported; see docs/rl.md for their measured speeds.

use burn::tensor::Device;

/// A CPU backend of burn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// `burn-flex` (feature `flex`).
    #[cfg(feature = "flex")]
    Flex,
    /// `burn-ndarray` (feature `ndarray`; deprecated by burn in favour of flex).
    #[cfg(feature = "ndarray")]
    NdArray,
}

impl Backend {
    /// The default: flex when compiled in, else ndarray.
    #[allow(unreachable_code)]
    pub fn default_cpu() -> Self {
        #[cfg(feature = "flex")]
        return Backend::Flex;
        #[cfg(feature = "ndarray")]
        return Backend::NdArray;
    }

    /// Every backend compiled in.
    pub fn available() -> Vec<Backend> {
        vec![
            #[cfg(feature = "flex")]
            Backend::Flex,
            #[cfg(feature = "ndarray")]
            Backend::NdArray,
        ]
    }

    /// The plain (non-autodiff) device.
    pub fn device(self) -> Device {
        match self {
            #[cfg(feature = "flex")]
            Backend::Flex => Device::flex(),
            #[cfg(feature = "ndarray")]
            #[allow(deprecated)]
            Backend::NdArray => Device::ndarray(),
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            #[cfg(feature = "flex")]
            Backend::Flex => "flex",
            #[cfg(feature = "ndarray")]
            Backend::NdArray => "ndarray",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Backend::available().into_iter().find(|b| b.name() == s).ok_or_else(|| {
            let names: Vec<_> = Backend::available().iter().map(|b| b.name()).collect();
            format!(
                "unknown or not compiled-in backend `{s}` (available: {})",
                names.join(", ")
            )
        })
    }
}
