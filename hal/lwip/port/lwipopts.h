/* lwIP options of lieact's boards (hal/lwip): NO_SYS (no threads), IPv4 with ARP, ICMP echo
   and UDP only, static pools and lwIP's own static heap: nothing calls malloc (the boards'
   no_heap link guard holds). Sized for one UDP socket at the MXT rate. */
#ifndef LIEACT_LWIPOPTS_H
#define LIEACT_LWIPOPTS_H

#define NO_SYS 1
#define SYS_LIGHTWEIGHT_PROT 0
#define LWIP_TIMERS 1
#define LWIP_SOCKET 0
#define LWIP_NETCONN 0
#define LWIP_SINGLE_NETIF 1

#define LWIP_IPV4 1
#define LWIP_IPV6 0
#define LWIP_ARP 1
#define LWIP_ETHERNET 1
#define LWIP_ICMP 1
#define LWIP_UDP 1
#define LWIP_TCP 0
#define LWIP_RAW 0
#define LWIP_DHCP 0
#define LWIP_AUTOIP 0
#define LWIP_IGMP 0
#define LWIP_DNS 0
#define IP_REASSEMBLY 0
#define IP_FRAG 0

#define MEM_LIBC_MALLOC 0
#define MEMP_MEM_MALLOC 0
#define MEM_ALIGNMENT 4

#if defined(LIEACT_LWIP_PROFILE_MXT)
/* The production MXT image (lieact::lwip_mxt, docs/mxt.md "Production image"): sized from its
   traffic. Every frame is one of: an MXT datagram, 196 B + UDP 8 + IPv4 20 + Ethernet 14 =
   238 B, one per cycle each way; ARP (42 B); ICMP echo (a default ping: 98 B). The NIC ring
   already drops frames above 256 B.
   - Received frames enter lwIP one at a time in Stack::poll(): UDP copies into the socket's
     ring and frees, an echo request is turned into its reply in place and freed after
     sending, unless the reply waits in an ARP entry for its station's address (referenced,
     not copied). 3 pool buffers of 256 B: one per ARP entry that may hold a waiting reply,
     one to receive.
   - The heap holds outgoing packets: a datagram (238 B + pbuf header, about 260 B) lives from
     udp_sendto() until the NIC took it, unless its peer's address is being resolved: then it
     waits in the ARP entry. No ARP queue (ARP_QUEUEING 0): lwIP keeps the newest packet per
     entry only, which is the one the controller wants (each move datagram supersedes the
     one before; the reply to the ARP request comes within the cycle on a LAN). The blocks
     (with lwIP's 8-byte header): a datagram 264 B, an ICMP port unreachable 96 B, an ARP
     request or reply 68 B (freed at once). The largest request: the next datagram while
     the robot entry's datagram and the other entry's ICMP wait (360 B live, at most three
     holes): 1152 B leaves 792 B of holes, so one holds 264 B whatever the order (3 x 263 <
     792); at 768 B first fit can be left with no such hole (docs/mxt.md, "Production image").
   - Two ARP entries: the robot controller and the station that pings the board.
   - One UDP pcb (the MXT socket). No path of this profile makes a REF/ROM pbuf (the MXT
     socket sends from PBUF_RAM with room for the headers, an ARP entry references a RAM or
     pool packet rather than copying it, no TCP, no fragmentation): the pool of their
     headers keeps the one entry lwIP's declaration needs. */
#define ARP_QUEUEING 0
#define ARP_TABLE_SIZE 2
#define MEM_SIZE 1152
#define MEMP_NUM_PBUF 1
#define MEMP_NUM_UDP_PCB 1
#define PBUF_POOL_SIZE 3
#define PBUF_POOL_BUFSIZE 256
#else
/* The general profile (lieact::lwip: the board tests with full-size frames, the HIL image). */
#define ARP_TABLE_SIZE 4
#define MEM_SIZE 6144
#define MEMP_NUM_PBUF 8
#define MEMP_NUM_UDP_PCB 2
#define MEMP_NUM_ARP_QUEUE 4
#define ARP_QUEUEING 1
#define PBUF_POOL_SIZE 8
#define PBUF_POOL_BUFSIZE 1536
#endif

#define LWIP_STATS 0
#define LWIP_NETIF_STATUS_CALLBACK 0
#define LWIP_NETIF_LINK_CALLBACK 0
#define LWIP_NETIF_LOOPBACK 0
#define LWIP_CHECKSUM_ON_COPY 0
#define ETH_PAD_SIZE 0

#endif
