//! Typed channels. Each file kind has an enum of its channels ([`FileChannel`]: topic, schema
//! name, JSON schema generated from the message type) and one constant per channel, a
//! [`Typed`] handle that ties the channel to its message type: writers and readers take the
//! handle, so a message cannot go on, or be read from, the wrong channel.

use std::marker::PhantomData;

use schemars::JsonSchema;

/// The channels of one kind of file.
pub trait FileChannel: Copy + Eq + std::fmt::Debug + 'static {
    /// Every channel, in the order the file declares them.
    const ALL: &'static [Self];

    /// Position in [`FileChannel::ALL`].
    fn index(self) -> usize;

    /// The MCAP topic, e.g. `/com`.
    fn topic(self) -> &'static str;

    /// The schema's name, e.g. `wbc.ComRef`.
    fn schema_name(self) -> &'static str;

    /// The JSON schema (draft 2020-12, subschemas inlined, as Foxglove reads them) of the
    /// channel's messages, generated from the message type.
    fn schema(self) -> schemars::Schema;

    /// The channel with this topic.
    fn from_topic(topic: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.topic() == topic)
    }
}

/// A channel of kind `C` whose messages are `M`.
#[derive(Debug)]
pub struct Typed<C, M> {
    channel: C,
    message: PhantomData<fn() -> M>,
}

impl<C: Copy, M> Clone for Typed<C, M> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<C: Copy, M> Copy for Typed<C, M> {}

impl<C: Copy, M> Typed<C, M> {
    pub(crate) const fn new(channel: C) -> Self {
        Self {
            channel,
            message: PhantomData,
        }
    }

    /// The channel.
    pub const fn channel(self) -> C {
        self.channel
    }
}

/// The JSON schema of `M` as channels carry it: draft 2020-12, every subschema inlined (no
/// `$ref`), doc comments as `description`s.
pub fn schema_of<M: JsonSchema>() -> schemars::Schema {
    schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator()
        .into_root_schema_for::<M>()
}

/// Declares a file kind's channel enum, its [`FileChannel`] impl and one [`Typed`] constant
/// per channel, from one table: `Variant => CONSTANT: MessageType, "topic", "schema name";`.
macro_rules! file_channels {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $(
                $(#[$vmeta:meta])*
                $variant:ident => $constant:ident: $msg:ty, $topic:literal, $schema:literal;
            )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $name {
            $( $(#[$vmeta])* $variant, )+
        }

        impl $name {
            /// Every channel, in the order the file declares them.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];

            /// The MCAP topic.
            pub fn topic(self) -> &'static str {
                match self {
                    $(Self::$variant => $topic,)+
                }
            }

            /// The schema's name.
            pub fn schema_name(self) -> &'static str {
                match self {
                    $(Self::$variant => $schema,)+
                }
            }

            /// The messages' JSON schema, generated from their type.
            pub fn schema(self) -> schemars::Schema {
                match self {
                    $(Self::$variant => $crate::format::channel::schema_of::<$msg>(),)+
                }
            }
        }

        impl $crate::format::channel::FileChannel for $name {
            const ALL: &'static [Self] = $name::ALL;

            fn index(self) -> usize {
                self as usize
            }

            fn topic(self) -> &'static str {
                $name::topic(self)
            }

            fn schema_name(self) -> &'static str {
                $name::schema_name(self)
            }

            fn schema(self) -> schemars::Schema {
                $name::schema(self)
            }
        }

        $(
            #[doc = concat!("`", $topic, "` (", $schema, "), typed.")]
            pub const $constant: $crate::format::channel::Typed<$name, $msg> =
                $crate::format::channel::Typed::new($name::$variant);
        )+
    };
}

pub(crate) use file_channels;
